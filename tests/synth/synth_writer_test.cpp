// The written synthetic dataset against independent recomputation: depth through Embree on the
// mesh read back from mesh.ply with the poses read back from transforms.json, flow between views,
// determinism, option checks.
#include "adf/synth/synth_writer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <nlohmann/json.hpp>
#include <vector>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/image.h"
#include "adf/core/transforms_json.h"
#include "adf/geometry/embree_scene.h"
#include "adf/geometry/mesh_io.h"
#include "adf/geometry/ray_triangle.h"
#include "support/test_support.h"

namespace adf {
namespace {

SynthOptions small_options() {
  SynthOptions o;
  o.views = 8;
  o.width = 64;
  o.height = 48;
  o.samples = 4;
  o.seed = 5;
  return o;
}

class SynthDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(test::temp_dir("synth_dataset"));
    write_synth_scene(*dir_, small_options());
    scene_ = new Scene(read_transforms_json(*dir_ / "transforms.json"));
    mesh_ = new TriangleMesh(read_mesh(*dir_ / "mesh.ply"));
    embree_ = new EmbreeScene(*mesh_);
  }
  static void TearDownTestSuite() {
    delete embree_;
    delete mesh_;
    delete scene_;
    delete dir_;
  }
  static ImageF depth(int view) { return read_image_float(*dir_ / "depth" / (synth_view_stem(view) + ".exr")); }
  // World-frame direction with camera-frame z = 1 through continuous pixel `p` of `view`.
  static Eigen::Vector3d ray_dir(int view, const Eigen::Vector2d& p) {
    return scene_->views[static_cast<std::size_t>(view)].cam_from_world.rotation.transpose() *
           scene_->camera_of(view).unproject(p);
  }
  static Eigen::Vector3d center(int view) { return camera_center(scene_->views[static_cast<std::size_t>(view)].cam_from_world); }

  static std::filesystem::path* dir_;
  static Scene* scene_;
  static TriangleMesh* mesh_;
  static EmbreeScene* embree_;
};
std::filesystem::path* SynthDataset::dir_ = nullptr;
Scene* SynthDataset::scene_ = nullptr;
TriangleMesh* SynthDataset::mesh_ = nullptr;
EmbreeScene* SynthDataset::embree_ = nullptr;

TEST_F(SynthDataset, WritesTheDatasetLayout) {
  ASSERT_EQ(scene_->views.size(), 8u);
  ASSERT_EQ(scene_->cameras.size(), 1u);
  const Camera& cam = scene_->cameras[0];
  EXPECT_EQ(cam.width, 64);
  EXPECT_EQ(cam.height, 48);
  EXPECT_NEAR(cam.fx, 32.0 / std::tan(std::numbers::pi / 6.0), 1e-9);  // 1e-9: json round trip of a double
  EXPECT_NEAR(cam.fy, cam.fx, 1e-9);
  EXPECT_NEAR(cam.cx, 32.0, 1e-12);
  EXPECT_NEAR(cam.cy, 24.0, 1e-12);
  EXPECT_FALSE(cam.has_distortion());
  for (int i = 0; i < 8; ++i) {
    const Image8 image = read_image_rgb8(scene_->views[static_cast<std::size_t>(i)].image_path);
    EXPECT_EQ(image.width, 64);
    EXPECT_EQ(image.height, 48);
    // Colours within [0.02, 0.98].
    const auto [lo, hi] = std::minmax_element(image.rgb.begin(), image.rgb.end());
    EXPECT_GE(*lo, 5);
    EXPECT_LE(*hi, 250);
  }
  EXPECT_TRUE(mesh_->has_colors());
  EXPECT_GT(mesh_->num_triangles(), 20000u);
  const auto info = nlohmann::json::parse(read_text_file(*dir_ / "synth.json"));
  EXPECT_EQ(info.at("seed").get<int>(), 5);
  EXPECT_EQ(info.at("views").get<int>(), 8);
  EXPECT_EQ(info.at("width").get<int>(), 64);
  EXPECT_EQ(info.at("height").get<int>(), 48);
  EXPECT_EQ(info.at("samples").get<int>(), 4);
}

TEST_F(SynthDataset, DepthEqualsEmbreeThroughPixelCentres) {
  int brute_checked = 0;
  for (int i = 0; i < 8; ++i) {
    const ImageF d = depth(i);
    ASSERT_EQ(d.width, 64);
    ASSERT_EQ(d.height, 48);
    ASSERT_EQ(d.channels, 1);
    const Eigen::Vector3f origin = center(i).cast<float>();
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x) {
        const Eigen::Vector3d dir = ray_dir(i, {x + 0.5, y + 0.5});
        const Hit hit = embree_->intersect(origin, dir.cast<float>());
        ASSERT_TRUE(hit.hit()) << "view " << i << " pixel " << x << "," << y;
        // 1e-5 relative: the same float ray through poses that went through transforms.json.
        EXPECT_NEAR(d.at(x, y), hit.t, 1e-5f * hit.t) << "view " << i << " pixel " << x << "," << y;
        if ((x * 7 + y * 13 + i) % 97 == 0) {  // a sparse subset against double-precision brute force
          const BruteForceHit ref = intersect_brute_force(*mesh_, center(i), dir);
          ASSERT_GE(ref.prim_id, 0);
          // 1e-4 relative: float32 camera rays and intersection over depths of 1 .. 9 m.
          EXPECT_NEAR(d.at(x, y), ref.t, 1e-4 * ref.t);
          ++brute_checked;
        }
      }
  }
  EXPECT_GT(brute_checked, 200);
}

TEST_F(SynthDataset, PointsReprojectWithTheExactFlow) {
  int visible = 0, samples = 0;
  std::vector<double> colour_diffs;
  for (int i = 0; i < 8; ++i) {
    const int j = (i + 1) % 8;
    const ImageF depth_i = depth(i);
    const Image8 image_i = read_image_rgb8(scene_->views[static_cast<std::size_t>(i)].image_path);
    const Image8 image_j = read_image_rgb8(scene_->views[static_cast<std::size_t>(j)].image_path);
    const Camera& cam = scene_->cameras[0];
    const Rigid3d& cam_i = scene_->views[static_cast<std::size_t>(i)].cam_from_world;
    const Rigid3d& cam_j = scene_->views[static_cast<std::size_t>(j)].cam_from_world;
    const Rigid3d j_from_i = cam_j * cam_i.inverse();
    for (int y = 1; y < cam.height; y += 3)
      for (int x = 1; x < cam.width; x += 3) {
        const Eigen::Vector2d p(x + 0.5, y + 0.5);
        // The exact flow from depth_i, K and the relative pose.
        const Eigen::Vector3d x_in_i = static_cast<double>(depth_i.at(x, y)) * cam.unproject(p);
        const Eigen::Vector3d x_in_j = j_from_i * x_in_i;
        if (x_in_j.z() <= 0.1) continue;
        const Eigen::Vector2d flow_px = cam.project(x_in_j) - p;
        // The surface point Embree finds from camera i, projected into j through the world.
        const Hit hit_i = embree_->intersect(center(i).cast<float>(), ray_dir(i, p).cast<float>());
        ASSERT_TRUE(hit_i.hit());
        const Eigen::Vector3d x_world = center(i) + static_cast<double>(hit_i.t) * ray_dir(i, p);
        const Eigen::Vector3d x_in_j_world = cam_j * x_world;
        const Eigen::Vector2d p_j = cam.project(x_in_j_world);
        // 1e-3 px: float32 depth (relative 1e-7) of points 1 .. 9 m away, f ~ 55 px.
        EXPECT_NEAR(p_j.x(), p.x() + flow_px.x(), 1e-3);
        EXPECT_NEAR(p_j.y(), p.y() + flow_px.y(), 1e-3);
        if (p_j.x() < 0 || p_j.y() < 0 || p_j.x() >= cam.width || p_j.y() >= cam.height) continue;
        ++samples;
        // Depth in j: Embree's first hit from camera j through p_j is the point itself unless
        // something nearer occludes it; it can never lie beyond the point.
        const Hit hit_j = embree_->intersect(center(j).cast<float>(), ray_dir(j, p_j).cast<float>());
        ASSERT_TRUE(hit_j.hit());
        const double z_j = x_in_j_world.z();
        // 1e-3 relative: float32 hits of rays re-aimed at a float32 point, depths <= 9 m.
        const double t_j = static_cast<double>(hit_j.t);
        EXPECT_LT(t_j, z_j * (1.0 + 1e-3)) << "view " << j << " sees through a surface";
        if (std::abs(t_j - z_j) < 1e-3 * z_j) {
          ++visible;
          const int xj = static_cast<int>(p_j.x()), yj = static_cast<int>(p_j.y());
          colour_diffs.push_back(static_cast<double>((image_i.color(x, y) - image_j.color(xj, yj)).cwiseAbs().mean()));
        }
      }
  }
  EXPECT_GT(samples, 1000);
  EXPECT_GT(visible, samples / 2);  // neighbouring views see most of each other's points
  // View-independent shading: the same point has about the same colour in both views. The
  // median is loose (0.1) because the nearest pixel in j is up to half a pixel off the point
  // and textures vary over a few pixels at this 64x48 resolution.
  std::nth_element(colour_diffs.begin(), colour_diffs.begin() + static_cast<long>(colour_diffs.size() / 2), colour_diffs.end());
  EXPECT_LT(colour_diffs[colour_diffs.size() / 2], 0.1);
}

std::vector<char> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(SynthWriter, SameSeedGivesIdenticalFilesWhateverTheThreadCount) {
  SynthOptions o = small_options();
  o.views = 3;
  const auto a = test::temp_dir("a"), b = test::temp_dir("b"), c = test::temp_dir("c");
  write_synth_scene(a, o);
  {
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    write_synth_scene(b, o);
  }
  o.seed = 6;
  write_synth_scene(c, o);
  for (int i = 0; i < 3; ++i) {
    const std::string png = "images/" + synth_view_stem(i) + ".png";
    const std::string exr = "depth/" + synth_view_stem(i) + ".exr";
    EXPECT_EQ(file_bytes(a / png), file_bytes(b / png)) << png;
    EXPECT_EQ(file_bytes(a / exr), file_bytes(b / exr)) << exr;
    EXPECT_NE(file_bytes(a / png), file_bytes(c / png)) << "another seed renders another scene";
  }
  EXPECT_EQ(file_bytes(a / "mesh.ply"), file_bytes(b / "mesh.ply"));
  EXPECT_EQ(file_bytes(a / "transforms.json"), file_bytes(b / "transforms.json"));
}

TEST(SynthOptions, CheckRejectsBadValues) {
  EXPECT_NO_THROW(SynthOptions{}.check());
  auto expect_bad = [](auto mutate, const char* field) {
    SynthOptions o;
    mutate(o);
    try {
      o.check();
      ADD_FAILURE() << "expected InputError for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_bad([](SynthOptions& o) { o.views = 1; }, "--views");
  expect_bad([](SynthOptions& o) { o.width = 7; }, "--width");
  expect_bad([](SynthOptions& o) { o.height = 0; }, "--height");
  expect_bad([](SynthOptions& o) { o.samples = 0; }, "--samples");
  expect_bad([](SynthOptions& o) { o.fov_x_deg = 170.0; }, "fov_x_deg");
  SynthOptions bad;
  bad.views = 0;
  EXPECT_THROW(write_synth_scene(test::temp_dir("never"), bad), InputError);
}

}  // namespace
}  // namespace adf
