// adf bake --stereo on the tiny model: the KITTI stereo layout, the manifest, disparities that
// are f b / Z of the written depths, resume and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "adf/bake/dataset_writer.h"
#include "adf/bake/disparity_io.h"
#include "adf/bake/flow_io.h"
#include "adf/bake/stereo_sample.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/image.h"
#include "bake_test_model.h"
#include "support/test_support.h"

namespace adf::bake {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// 2 frames, 2 KITTI and 2 PFM disparities, 2 depths, 7 masks, viz, the manifest entry.
constexpr std::size_t kFilesPerSample = 17;

BakeOptions stereo_options() {
  BakeOptions o;
  o.pairs = 2;
  o.seed = 4;
  o.stereo.enabled = true;
  o.stereo.baseline = "0.05r:0.1r";
  return o;
}

BakeSummary bake(const fs::path& dir, const BakeOptions& options = stereo_options()) {
  return bake_dataset(test::tiny_bake_model(), "tiny-model", dir, options, {}, nullptr);
}

Eigen::Matrix4d matrix(const json& m) {
  Eigen::Matrix4d out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = m[r][c].get<double>();
  return out;
}

TEST(StereoBake, WritesTheKittiStereoLayoutWithDisparityFromDepth) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const auto dir = test::temp_dir("stereo_layout");
  // The tiny model's labels are poor: every mask at its loosest, so that both views keep pixels.
  BakeOptions options = stereo_options();
  for (const MaskSpec& spec : kMasks) options.bake.thresholds[spec.mask] = spec.max_threshold;
  EXPECT_EQ(bake(dir, options).baked, 2);
  const json manifest = json::parse(read_text_file(dir / "manifest.json"));
  EXPECT_EQ(manifest["kind"], "stereo");
  EXPECT_EQ(manifest["foreground_pieces"], 0);
  EXPECT_EQ(manifest["baseline"]["range"], "0.05r:0.1r");
  const double radius = manifest["baseline"]["camera_radius"].get<double>();
  ASSERT_EQ(manifest["pairs"].size(), 2u);
  for (const json& e : manifest["pairs"]) {
    const std::string id = e["id"];
    const double b = e["baseline"].get<double>(), fx = e["K"][0][0].get<double>();
    EXPECT_GE(b, 0.05 * radius);
    EXPECT_LE(b, 0.1 * radius);
    // Rectified: the same rotation, the right centre b along the left camera's x axis.
    const Eigen::Matrix4d left = matrix(e["cam_from_world_left"]), right = matrix(e["cam_from_world_right"]);
    EXPECT_TRUE(left.block(0, 0, 3, 3) == right.block(0, 0, 3, 3));
    EXPECT_NEAR(left(0, 3) - right(0, 3), b, 1e-12);  // 1e-12: double rounding
    EXPECT_EQ(left(1, 3), right(1, 3));
    EXPECT_EQ(left(2, 3), right(2, 3));
    EXPECT_EQ(e["files"]["left"], "image_2/" + id + "_10.png");
    EXPECT_EQ(e["files"]["right"], "image_3/" + id + "_10.png");
    EXPECT_EQ(e["files"]["disparity_kitti_left"], "disp_occ_0/" + id + "_10.png");
    EXPECT_EQ(e["files"]["disparity_kitti_right"], "disp_occ_1/" + id + "_10.png");
    for (const char* side : {"left", "right"}) {
      const std::string s(side);
      const ImageF depth = read_image_float(dir / e["files"]["depth_" + s].get<std::string>());
      const DisparityMap pfm = read_disparity_pfm(dir / e["files"]["disparity_pfm_" + s].get<std::string>());
      const DisparityMap kitti = read_disparity_kitti_png(dir / e["files"]["disparity_kitti_" + s].get<std::string>());
      ASSERT_EQ(pfm.num_pixels(), depth.data.size());
      std::size_t valued = 0, valid = 0;
      for (std::size_t p = 0; p < pfm.num_pixels(); ++p) {
        const float z = depth.data[p];
        EXPECT_EQ(pfm.is_valid(p), std::isfinite(z)) << s << " " << p;  // unfiltered: every pixel with a depth
        if (!std::isfinite(z)) {
          EXPECT_FALSE(kitti.valid[p]);
          continue;
        }
        ++valued;
        const double exact = fx * b / static_cast<double>(z);
        EXPECT_NEAR(pfm.disparity_px[p], exact, 1e-6 * exact);  // 1e-6 relative: float32
        if (kitti.valid[p]) {
          ++valid;
          EXPECT_NEAR(kitti.disparity_px[p], exact, 0.5 / 256.0 + 1e-5);  // half a 1/256 step
        }
      }
      EXPECT_GT(valued, 0u) << s;
      EXPECT_GT(valid, 0u) << s;
      EXPECT_LE(valid, valued) << s;
    }
    // disp_occ_0's validity is the left view's final validity (masks/<id>_valid.exr).
    const ImageF valid_mask = read_image_float(dir / e["files"]["masks"]["valid"].get<std::string>());
    const DisparityMap kitti_left = read_disparity_kitti_png(dir / e["files"]["disparity_kitti_left"].get<std::string>());
    for (std::size_t p = 0; p < kitti_left.num_pixels(); ++p)
      EXPECT_EQ(kitti_left.valid[p], valid_mask.data[p] > 0.5f ? 1 : 0) << p;
  }
}

TEST(StereoBake, SameSeedGivesByteIdenticalDatasetsAndResumeRebakesOnlyIncompleteSamples) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const auto a = test::temp_dir("stereo_a"), b = test::temp_dir("stereo_b");
  bake(a);
  BakeOptions one_in_flight = stereo_options();
  one_in_flight.pairs_in_flight = 1;  // the dataset does not depend on it
  bake(b, one_in_flight);
  const auto fa = test::read_tree(a), fb = test::read_tree(b);
  EXPECT_EQ(fa.size(), 2u * kFilesPerSample + 1u);  // + manifest.json
  for (const auto& [name, bytes] : fa) EXPECT_TRUE(fb.count(name) && fb.at(name) == bytes) << name;
  // An interrupted sample (its entry gone) and another that lost a file are baked again.
  fs::remove(a / "manifest" / "000001.json");
  fs::remove(a / "disp_occ_1" / "000000_10.png");
  fs::remove(a / "manifest.json");
  const BakeSummary s = bake(a);
  EXPECT_EQ(s.baked, 2);
  EXPECT_EQ(s.skipped, 0);
  EXPECT_TRUE(test::read_tree(a) == fa);
  fs::remove(a / "disparity" / "000001_right.pfm");
  const BakeSummary again = bake(a);
  EXPECT_EQ(again.baked, 1);
  EXPECT_EQ(again.skipped, 1);
  EXPECT_TRUE(test::read_tree(a) == fa);
}

TEST(StereoBake, FlowDatasetsSayTheirKindAndStereoRejectsAPairsFile) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  BakeOptions flow;
  flow.pairs = 1;
  flow.bake.num_foreground = 0;
  const auto dir = test::temp_dir("flow_kind");
  bake(dir, flow);
  EXPECT_EQ(json::parse(read_text_file(dir / "manifest.json"))["kind"], "flow");
  BakeOptions with_file = stereo_options();
  with_file.pairs_file = dir / "pairs.json";
  EXPECT_THROW(with_file.check(), InputError);
  BakeOptions bad = stereo_options();
  bad.stereo.baseline = "0.1";
  EXPECT_THROW(bad.check(), InputError);
}

// A wall at z = 5 and a nearer square at z = 2.5 (left columns 20..29), fx = 50, b = 0.4: the
// wall's disparity is 4 px, the square's 8 px (right columns 12..21). The right view's validity
// rejects the wall it sees where the left view sees the square (x 22..25: left/right check), the
// pixels beside a disparity jump of 4 px (11, 12, 21, 22: boundary) and those whose match leaves
// the left frame (60..63).
TEST(StereoBake, RightViewValidityIsTheLeftRightCheckTheBoundaryAndTheFrame) {
  const int w = 64, h = 4;
  std::vector<float> depth_left(w * h, 5.0f), depth_right(w * h, 5.0f), disparity_right(w * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 20; x < 30; ++x) depth_left[y * w + x] = 2.5f;
    for (int x = 12; x < 22; ++x) depth_right[y * w + x] = 2.5f;
  }
  disparity_from_depth(depth_right, 50.0, 0.4, disparity_right);
  EXPECT_EQ(disparity_right[0], 4.0f);
  EXPECT_EQ(disparity_right[12], 8.0f);
  const std::vector<std::uint8_t> valid = right_view_validity(w, h, depth_left, depth_right, disparity_right, {});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool rejected = x == 11 || x == 12 || x == 21 || (x >= 22 && x <= 25) || x >= 60;
      EXPECT_EQ(valid[y * w + x], rejected ? 0 : 1) << x << ", " << y;
    }
}

}  // namespace
}  // namespace adf::bake
