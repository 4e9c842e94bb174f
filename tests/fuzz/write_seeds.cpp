// adf_fuzz_seeds OUT: writes each fuzz target's seed corpus into OUT/<target>/ with the
// project's own writers (the files the readers meet in use), so that the seeds follow the
// formats as they change. The manifest's seed is a fixture (seeds/manifest/), written by a bake.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "adf/bake/disparity_io.h"
#include "adf/bake/flow_io.h"
#include "adf/core/atomic_file.h"
#include "adf/core/colmap.h"
#include "adf/core/transforms_json.h"
#include "adf/field/model.h"
#include "fuzz_support.h"

namespace {

namespace fs = std::filesystem;

using adf::read_text_file;
using adf::write_text_atomically;

// Two cameras (a pinhole and a distorted one), three views, a few points.
adf::Scene small_scene(bool fisheye) {
  adf::Scene scene;
  adf::Camera pinhole;
  pinhole.width = 64, pinhole.height = 48, pinhole.fx = pinhole.fy = 60.0, pinhole.cx = 32.0, pinhole.cy = 24.0;
  adf::Camera distorted = pinhole;
  distorted.model = fisheye ? adf::CameraModel::OpenCVFisheye : adf::CameraModel::OpenCV;
  distorted.k1 = 0.05, distorted.k2 = -0.01;
  if (!fisheye) distorted.p1 = 0.001;
  scene.cameras = {pinhole, distorted};
  for (int v = 0; v < 3; ++v) {
    adf::View view;
    view.name = "frame_" + std::to_string(v) + ".png";
    view.camera_index = v == 2 ? 1 : 0;
    view.cam_from_world.rotation = Eigen::AngleAxisd(0.1 * v, Eigen::Vector3d::UnitY()).toRotationMatrix();
    view.cam_from_world.translation = Eigen::Vector3d(-0.2 * v, 0.0, 3.0);
    scene.views.push_back(view);
  }
  scene.points = {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.1, -0.2, 0.3)};
  return scene;
}

void write_colmap_seed(const fs::path& work, const fs::path& out, bool binary, bool fisheye) {
  const fs::path model = work / (std::string("colmap_") + (binary ? "bin" : "txt") + (fisheye ? "_fisheye" : ""));
  adf::write_colmap_model(model, small_scene(fisheye), binary);
  const std::string ext = binary ? ".bin" : ".txt";
  const std::string sep(adf::fuzz::kPartSeparator);
  write_text_atomically(out / (std::string("seed") + (fisheye ? "_fisheye" : "")),
      read_text_file(model / ("cameras" + ext)) + sep + read_text_file(model / ("images" + ext)) + sep +
          read_text_file(model / ("points3D" + ext)));
}

void write_checkpoint_seed(const fs::path& work, const fs::path& out) {
  adf::field::FieldConfig config;  // small but complete: every blob and header field is present
  config.n_levels = 2;
  config.log2_hashmap_size = 6;
  config.density_hidden_width = 16;
  config.color_hidden_width = 16;
  adf::field::OccupancyGridOptions occupancy;
  occupancy.resolution = 8;
  adf::field::Model model(config, occupancy);
  const adf::Scene scene = small_scene(false);
  model.cameras = scene.cameras;
  for (const adf::View& v : scene.views) model.views.push_back({v.name, v.camera_index, v.cam_from_world, false});
  model.views[1].holdout = model.views[2].holdout = true;
  model.holdout_pairs.push_back({1, 2, true, 5.0});
  model.steps = 7;
  adf::field::save_model(work / "model", model);
  const std::string bytes = read_text_file(adf::field::model_checkpoint_path(work / "model"));
  write_text_atomically(out / "seed", bytes.substr(0, bytes.size() - 8));  // the harness appends the checksum
}

void write_flow_seeds(const fs::path& work, const fs::path& out) {
  adf::bake::FlowField flow(5, 4, true);
  for (std::size_t p = 0; p < flow.num_pixels(); ++p) {
    flow.uv[2 * p] = 0.25f * static_cast<float>(p) - 2.0f;
    flow.uv[2 * p + 1] = -0.5f * static_cast<float>(p % 3);
  }
  flow.valid[3] = 0;
  adf::bake::write_flow_kitti_png(work / "flow.png", flow);
  adf::bake::write_flow_flo(work / "flow.flo", flow);
  adf::bake::write_flow_pfm(work / "flow.pfm", flow);
  adf::ImageF depth(3, 2, 1);
  for (std::size_t k = 0; k < depth.data.size(); ++k) depth.data[k] = 1.5f + static_cast<float>(k);
  adf::bake::write_pfm(work / "depth.pfm", depth);
  write_text_atomically(out / "flow_kitti_png" / "seed", read_text_file(work / "flow.png"));
  write_text_atomically(out / "flow_flo" / "seed", read_text_file(work / "flow.flo"));
  write_text_atomically(out / "flow_pfm" / "seed_flow", read_text_file(work / "flow.pfm"));
  write_text_atomically(out / "flow_pfm" / "seed_depth", read_text_file(work / "depth.pfm"));
  adf::bake::DisparityMap disparity(5, 4, true);
  for (std::size_t p = 0; p < disparity.num_pixels(); ++p) disparity.disparity_px[p] = 0.5f * static_cast<float>(p);
  disparity.valid[3] = 0;
  adf::bake::write_disparity_kitti_png(work / "disparity.png", disparity);
  adf::bake::write_disparity_pfm(work / "disparity.pfm", disparity);
  write_text_atomically(out / "disparity_kitti_png" / "seed", read_text_file(work / "disparity.png"));
  write_text_atomically(out / "disparity_pfm" / "seed", read_text_file(work / "disparity.pfm"));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: adf_fuzz_seeds OUT\n");
    return 2;
  }
  const fs::path out = argv[1];
  const fs::path work = out / ".work";
  try {
    fs::remove_all(work);
    fs::create_directories(work);
    for (bool fisheye : {false, true}) {
      const fs::path json = work / (fisheye ? "fisheye" : "opencv") / "transforms.json";
      adf::write_transforms_json(json, small_scene(fisheye));
      write_text_atomically(out / "transforms_json" / (fisheye ? "seed_fisheye" : "seed_opencv"), read_text_file(json));
      write_colmap_seed(work, out / "colmap_text", false, fisheye);
      write_colmap_seed(work, out / "colmap_binary", true, fisheye);
    }
    write_text_atomically(out / "transforms_json" / "seed_angle",
        R"({"camera_angle_x": 0.69, "w": 64, "h": 48, "aabb_scale": 4, "frames": [)"
        R"({"file_path": "a", "transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,2],[0,0,0,1]]},)"
        R"({"file_path": "b", "fl_x": 50, "k1": 0.1, "transform_matrix": [[1,0,0,0.1],[0,1,0,0],[0,0,1,2],[0,0,0,1]]}]})");
    write_checkpoint_seed(work, out / "checkpoint");
    write_text_atomically(out / "pairs_file" / "seed_views", R"([{"i": 0, "j": 1}, {"i": 3, "j": 2}])");
    write_text_atomically(out / "pairs_file" / "seed_poses",
        R"([{"cam_from_world_i": [[1,0,0,0],[0,1,0,0],[0,0,1,3],[0,0,0,1]],)"
        R"( "cam_from_world_j": [[1,0,0,-0.1],[0,1,0,0],[0,0,1,3],[0,0,0,1]]}])");
    write_flow_seeds(work, out);
    fs::remove_all(work);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "adf_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
