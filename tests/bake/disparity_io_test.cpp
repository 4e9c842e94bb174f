#include "adf/bake/disparity_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "adf/bake/flow_io.h"
#include "adf/core/error.h"
#include "adf/core/random.h"
#include "support/test_support.h"

namespace adf::bake {
namespace {

DisparityMap random_disparity(int w, int h, std::uint64_t seed) {
  Pcg32 rng(seed);
  DisparityMap d(w, h, true);
  for (float& value : d.disparity_px) value = rng.next_float() * 200.0f;
  for (auto& v : d.valid) v = rng.next_below(4) != 0 ? 1 : 0;
  return d;
}

TEST(DisparityIo, KittiPngRoundTripQuantisesTo1Over256AndKeepsValidity) {
  const auto dir = test::temp_dir("disp_kitti");
  DisparityMap d = random_disparity(13, 7, 3);
  d.disparity_px[0] = 1e-4f, d.valid[0] = 1;  // rounds to 0: kept valid as 1/256
  d.disparity_px[1] = 400.0f, d.valid[1] = 1;  // clamped to 65535 / 256
  d.disparity_px[2] = std::numeric_limits<float>::quiet_NaN(), d.valid[2] = 1;  // written invalid
  write_disparity_kitti_png(dir / "d.png", d);
  const DisparityMap r = read_disparity_kitti_png(dir / "d.png");
  ASSERT_EQ(r.width, 13);
  ASSERT_EQ(r.height, 7);
  for (std::size_t p = 0; p < d.num_pixels(); ++p) {
    const bool valid = d.valid[p] && std::isfinite(d.disparity_px[p]);
    EXPECT_EQ(r.valid[p], valid ? 1 : 0) << p;
    if (!valid || p < 2) continue;
    EXPECT_LE(std::fabs(r.disparity_px[p] - d.disparity_px[p]), 0.5f / 256.0f + 1e-6f) << p;  // half a step
  }
  EXPECT_EQ(r.disparity_px[0], kKittiMinDisparityPx);
  EXPECT_EQ(r.disparity_px[1], kKittiMaxDisparityPx);
  // Values on the 1/256 grid read back exactly.
  write_disparity_kitti_png(dir / "e.png", r);
  const DisparityMap again = read_disparity_kitti_png(dir / "e.png");
  EXPECT_EQ(again.disparity_px, r.disparity_px);
  EXPECT_EQ(again.valid, r.valid);
}

TEST(DisparityIo, PfmRoundTripIsExactWithUnknownPixelsInvalid) {
  const auto dir = test::temp_dir("disp_pfm");
  DisparityMap d = random_disparity(9, 5, 4);
  d.disparity_px[3] = std::numeric_limits<float>::infinity();
  write_disparity_pfm(dir / "d.pfm", d);
  const ImageF raw = read_pfm(dir / "d.pfm");
  EXPECT_EQ(raw.channels, 1);  // SceneFlow's 'Pf'
  const DisparityMap r = read_disparity_pfm(dir / "d.pfm");
  for (std::size_t p = 0; p < d.num_pixels(); ++p) {
    const bool valid = d.valid[p] && std::isfinite(d.disparity_px[p]);
    EXPECT_EQ(r.is_valid(p), valid) << p;
    if (valid) EXPECT_EQ(r.disparity_px[p], d.disparity_px[p]) << p;
    else EXPECT_EQ(r.disparity_px[p], kUnknownFlowPx) << p;
  }
  // A dense map reads back without a mask.
  DisparityMap dense = d;
  dense.valid.clear();
  dense.disparity_px[3] = 1.0f;
  write_disparity_pfm(dir / "dense.pfm", dense);
  EXPECT_TRUE(read_disparity_pfm(dir / "dense.pfm").valid.empty());
}

TEST(DisparityIo, BadFilesAreInputErrorsNamingTheFile) {
  const auto dir = test::temp_dir("disp_bad");
  test::expect_input_error_naming(dir / "missing.png", [](const auto& p) { read_disparity_kitti_png(p); }, "does not exist");
  FlowField flow(4, 3, true);
  write_flow_kitti_png(dir / "flow.png", flow);  // 3 channels
  test::expect_input_error_naming(dir / "flow.png", [](const auto& p) { read_disparity_kitti_png(p); }, "1 channel");
  Image8 rgb(4, 3);
  write_png(dir / "rgb.png", rgb);
  test::expect_input_error_naming(dir / "rgb.png", [](const auto& p) { read_disparity_kitti_png(p); }, "16-bit");
  write_flow_pfm(dir / "flow.pfm", flow);
  test::expect_input_error_naming(dir / "flow.pfm", [](const auto& p) { read_disparity_pfm(p); }, "1-channel");
}

}  // namespace
}  // namespace adf::bake
