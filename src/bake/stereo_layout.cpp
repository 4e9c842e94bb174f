// The stereo dataset's files of one sample (docs/format.md, "Stereo datasets"): the KITTI 2015
// stereo layout (image_2/ left, image_3/ right, disp_occ_0/ and disp_occ_1/ disparities), PFM
// disparities, the left view's masks, both depths and a visualisation.
#include <algorithm>
#include <cmath>
#include <memory>

#include "adf/bake/disparity_io.h"
#include "adf/bake/flow_viz.h"
#include "adf/bake/stereo_sample.h"
#include "sample_layout.h"

namespace adf::bake {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json stereo_files_json(const std::string& id) {
  return {{"left", "image_2/" + id + "_10.png"},
          {"right", "image_3/" + id + "_10.png"},
          {"disparity_kitti_left", "disp_occ_0/" + id + "_10.png"},
          {"disparity_kitti_right", "disp_occ_1/" + id + "_10.png"},
          {"disparity_pfm_left", "disparity/" + id + "_left.pfm"},
          {"disparity_pfm_right", "disparity/" + id + "_right.pfm"},
          {"depth_left", "depth/" + id + "_left.exr"},
          {"depth_right", "depth/" + id + "_right.exr"},
          {"masks", mask_files_json(id)},
          {"viz", "viz/" + id + ".png"}};
}

// The PFM keeps every pixel that has a disparity value, before the masks.
DisparityMap unfiltered(const DisparityMap& disparity, const std::vector<std::uint8_t>& has_value) {
  DisparityMap d = disparity;
  d.valid = has_value;
  return d;
}

json disparity_statistics(const DisparityMap& d) {
  std::vector<float> valid;
  for (std::size_t p = 0; p < d.num_pixels(); ++p)
    if (d.is_valid(p) && std::isfinite(d.disparity_px[p])) valid.push_back(d.disparity_px[p]);
  if (valid.empty()) return {{"valid_fraction", 0.0}, {"min_px", nullptr}, {"median_px", nullptr}, {"max_px", nullptr}};
  std::sort(valid.begin(), valid.end());
  return {{"valid_fraction", static_cast<double>(valid.size()) / static_cast<double>(d.num_pixels())},
          {"min_px", valid.front()},
          {"median_px", valid[valid.size() / 2]},
          {"max_px", valid.back()}};
}

PendingSample bake_stereo_sample(const PairRenderer& renderer, PairJob& job, const BakeOptions& options) {
  const Camera& camera = job.camera;
  StereoPair sample;
  sample.pair = job.pair;
  sample.baseline = job.baseline;
  PendingSample p;
  p.id = pair_id(job.index);
  auto baked = std::make_shared<const BakedStereo>(bake_stereo(renderer, camera, sample, options.bake));
  const json files = stereo_files_json(p.id);
  json statistics = mask_statistics(baked->pair);
  statistics["disparity_left"] = disparity_statistics(baked->left);
  statistics["disparity_right"] = disparity_statistics(baked->right);
  p.entry = {{"id", p.id},
             {"width", camera.width},
             {"height", camera.height},
             {"K", matrix_json(camera.K())},
             {"cam_from_world_left", matrix_json(sample.pair.cam_from_world_i.matrix())},
             {"cam_from_world_right", matrix_json(sample.pair.cam_from_world_j.matrix())},
             {"baseline", sample.baseline},
             {"source_view", sample.pair.source_view},
             {"overlap_estimate", sample.pair.overlap},
             {"renderer", renderer_name(renderer.kind())},
             {"files", files},
             {"statistics", statistics}};
  const auto path = [files](const char* key) { return files[key].get<std::string>(); };
  const std::shared_ptr<const BakedPair> pair(baked, &baked->pair);
  p.writes = {
      [=](const fs::path& out) { write_png(out / path("left"), pair->frame_i); },
      [=](const fs::path& out) { write_png(out / path("right"), pair->frame_j); },
      [=](const fs::path& out) { write_disparity_kitti_png(out / path("disparity_kitti_left"), baked->left); },
      [=](const fs::path& out) { write_disparity_kitti_png(out / path("disparity_kitti_right"), baked->right); },
      [=](const fs::path& out) {
        write_disparity_pfm(out / path("disparity_pfm_left"), unfiltered(baked->left, baked->has_left));
      },
      [=](const fs::path& out) {
        write_disparity_pfm(out / path("disparity_pfm_right"), unfiltered(baked->right, baked->has_right));
      },
      [=](const fs::path& out) { write_exr(out / path("depth_left"), exr_plane(pair->depth_i, 0)); },
      [=](const fs::path& out) { write_exr(out / path("depth_right"), exr_plane(pair->depth_j, 0)); },
      [=](const fs::path& out) {
        write_png(out / path("viz"), flow_validity_side_by_side(pair->flow, {}, &pair->frame_i));
      },
  };
  add_mask_writes(p, pair);
  return p;
}

}  // namespace

SampleLayout stereo_layout() {
  return {"stereo",
          {"image_2", "image_3", "disp_occ_0", "disp_occ_1", "disparity", "masks", "depth", "viz", "manifest"},
          stereo_files_json,
          bake_stereo_sample};
}

}  // namespace adf::bake
