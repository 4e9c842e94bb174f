#include "adf/bake/masks.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <limits>
#include <vector>

#include "adf/bake/ssim.h"
#include "adf/core/error.h"
#include "adf/core/random.h"

namespace adf::bake {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(Masks, ConfidenceSeparatesSurfacesFromFloaters) {
  // 1e-6: float32 differences of depths ~2 (2.1f - 2.0f is not 0.1f).
  EXPECT_NEAR(confidence(2.0f, 2.1f), 0.1 / 4.1, 1e-6);  // a sharp surface
  EXPECT_FLOAT_EQ(confidence(1.0f, 3.0f), 0.5f);         // a spread-out floater
  EXPECT_EQ(confidence(0.0f, 0.0f), 1.0f);               // undefined: worst
  EXPECT_EQ(confidence(kNaN, 1.0f), 1.0f);
  const std::vector<float> t_low = {2.0f, 1.0f}, t_high = {2.1f, 3.0f};
  std::vector<float> m_conf(2);
  confidence_map(t_low, t_high, m_conf);
  const MaskResult r = combine_masks(2, MaskInputs{}.with(Mask::kConf, m_conf));
  EXPECT_EQ(r.valid, (std::vector<std::uint8_t>{1, 0}));
  EXPECT_EQ(r.rejected[1], mask_bit(Mask::kConf));
}

TEST(Masks, DepthConsistency) {
  EXPECT_EQ(depth_consistency(2.0f, 2.0f), 0.0f);
  // 1e-6: float32 differences of depths ~2.
  EXPECT_NEAR(depth_consistency(2.02f, 2.0f), 0.02 / 4.02, 1e-6);  // below 0.01: kept
  EXPECT_NEAR(depth_consistency(2.0f, 2.1f), 0.1 / 4.1, 1e-6);     // above: rejected
  EXPECT_EQ(depth_consistency(kNaN, 2.0f), 1.0f);
  EXPECT_EQ(depth_consistency(-1.0f, -1.0f), 1.0f);
  const std::vector<float> z_j = {2.02f, 2.0f, kNaN}, z_i = {2.0f, 2.1f, 2.0f};
  std::vector<float> m_dc(3);
  depth_consistency_map(z_j, z_i, m_dc);
  const MaskResult r = combine_masks(3, MaskInputs{}.with(Mask::kDc, m_dc));
  EXPECT_EQ(r.valid, (std::vector<std::uint8_t>{1, 0, 0}));
  EXPECT_EQ(r.num_rejected_by[static_cast<int>(Mask::kDc)], 2u);
}

// A silhouette: the left columns move 10 px (a near object), the right ones 2 px (the wall
// behind), with a smooth 0.5 px/pixel ramp inside each. The columns either side of the step are
// motion-boundary pixels (11 -> 3.5: 7.5 px), the rest are kept; a pixel beside one without a flow
// value (its ray missed) gets +inf, and the pixel without a value NaN (both rejected).
TEST(Masks, MotionBoundaryRejectsBothSidesOfASilhouette) {
  const int w = 6, h = 3;
  std::vector<float> uv(2 * w * h);
  std::vector<std::uint8_t> has_flow(w * h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = static_cast<std::size_t>(y * w + x);
      uv[2 * p] = x < 3 ? 10.0f + 0.5f * x : 2.0f + 0.5f * x;
      uv[2 * p + 1] = 0.25f * y;  // a vertical ramp: 0.25 px between rows
    }
  has_flow[2 * w + 5] = 0;  // bottom-right ray found no surface
  std::vector<float> m_mb(w * h);
  motion_boundary_map(w, h, uv, has_flow, m_mb);
  // Exact in float: differences of values with few mantissa bits.
  EXPECT_EQ(m_mb[0 * w + 0], 0.5f);  // corner: right and lower neighbours only
  EXPECT_EQ(m_mb[1 * w + 1], 0.5f);  // interior of the near object
  EXPECT_EQ(m_mb[1 * w + 2], 7.5f);  // 11.0 -> 3.5 across the step
  EXPECT_EQ(m_mb[1 * w + 3], 7.5f);
  EXPECT_EQ(m_mb[0 * w + 4], 0.5f);                                    // the wall
  EXPECT_EQ(m_mb[1 * w + 5], std::numeric_limits<float>::infinity());  // beside the miss
  EXPECT_TRUE(std::isnan(m_mb[2 * w + 5]));
  const MaskResult r = combine_masks(m_mb.size(), MaskInputs{}.with(Mask::kMb, m_mb));
  const std::vector<std::uint8_t> expected = {1, 1, 0, 0, 1, 1,   // row 0
                                              1, 1, 0, 0, 1, 0,   // row 1
                                              1, 1, 0, 0, 0, 0};  // row 2
  EXPECT_EQ(r.valid, expected);
  EXPECT_EQ(r.rejected[1 * w + 2], mask_bit(Mask::kMb));
}

TEST(Masks, MotionBoundaryOfASingleRowAndColumn) {
  const std::vector<float> uv = {0.0f, 0.0f, 3.0f, 4.0f};  // a jump of 5 px
  const std::vector<std::uint8_t> has = {1, 1};
  std::vector<float> row(2), column(2);
  motion_boundary_map(2, 1, uv, has, row);
  motion_boundary_map(1, 2, uv, has, column);
  EXPECT_EQ(row, (std::vector<float>{5.0f, 5.0f}));
  EXPECT_EQ(column, (std::vector<float>{5.0f, 5.0f}));
}

TEST(Masks, OccluderInFrontIsRejected) {
  // AO_occ is the probability of a surface between camera j and Z_i': an occluder gives ~1.
  const std::vector<float> ao = {0.05f, 0.95f, 0.3f, 0.29f, kNaN};
  const MaskResult r = combine_masks(ao.size(), MaskInputs{}.with(Mask::kOcc, ao));
  EXPECT_EQ(r.valid, (std::vector<std::uint8_t>{1, 0, 0, 1, 0}));  // 0.3 itself counts as occluded
  EXPECT_EQ(r.rejected[1], mask_bit(Mask::kOcc));
  EXPECT_EQ(r.num_valid, 2u);
}

TEST(Masks, TexturelessWallPassesSsim) {
  // SSIM of two equal flat patches is 1 (C1/C1 * C2/C2): M_ssim = 0 keeps the label. Such walls
  // are left to M_conf (weak reconstruction) rather than M_ssim.
  ImageF wall(24, 24, 3);
  for (float& v : wall.data) v = 0.4f;
  const ImageF m_flat = ssim_error_map(ssim(wall, wall).map);
  // A wall seen slightly brighter stays valid too (luminance term ~0.999).
  ImageF brighter = wall;
  for (float& v : brighter.data) v = 0.42f;
  const ImageF m_bright = ssim_error_map(ssim(wall, brighter).map);
  // A wrong match (texture against the flat wall) is rejected.
  ImageF texture(24, 24, 3);
  Pcg32 rng(3);
  for (float& v : texture.data) v = rng.next_float();
  const ImageF m_wrong = ssim_error_map(ssim(texture, wall).map);
  const std::size_t n = m_flat.data.size();
  EXPECT_EQ(combine_masks(n, MaskInputs{}.with(Mask::kSsim, m_flat.data)).num_valid, n);
  EXPECT_EQ(combine_masks(n, MaskInputs{}.with(Mask::kSsim, m_bright.data)).num_valid, n);
  EXPECT_EQ(combine_masks(n, MaskInputs{}.with(Mask::kSsim, m_wrong.data)).num_valid, 0u);
}

TEST(Masks, AllTestsCombineAndReportReasons) {
  const std::vector<float> ao = {0.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.5f};
  const std::vector<float> m_ssim = {0.05f, 0.05f, 0.2f, 0.05f, 0.05f, 0.2f};
  const std::vector<float> m_conf = {0.1f, 0.1f, 0.1f, 0.4f, 0.1f, 0.1f};
  const std::vector<float> m_dc = {0.001f, 0.001f, 0.001f, 0.001f, 0.001f, 0.02f};
  const std::vector<std::uint8_t> in_frame = {1, 1, 1, 1, 0, 1};
  const std::vector<float> m_mb = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 3.0f};  // 3 px itself is a boundary
  const MaskResult r = combine_masks(6, MaskInputs{}
                                            .with(Mask::kOcc, ao)
                                            .with(Mask::kSsim, m_ssim)
                                            .with(Mask::kConf, m_conf)
                                            .with(Mask::kDc, m_dc)
                                            .with(Mask::kMb, m_mb)
                                            .with_in_frame(in_frame));
  const std::uint8_t occ = mask_bit(Mask::kOcc), ssim = mask_bit(Mask::kSsim), conf = mask_bit(Mask::kConf),
                     dc = mask_bit(Mask::kDc), mb = mask_bit(Mask::kMb);
  EXPECT_EQ(r.valid, (std::vector<std::uint8_t>{1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(r.rejected,
            (std::vector<std::uint8_t>{
                0, occ, ssim, conf, kRejectOutOfFrame, static_cast<std::uint8_t>(occ | ssim | dc | mb)}));
  EXPECT_EQ(r.num_valid, 1u);
  EXPECT_EQ(r.num_rejected_by, (std::array<std::size_t, kNumMasks>{2, 2, 1, 1, 1}));  // occ ssim conf dc mb
  EXPECT_EQ(r.num_out_of_frame, 1u);
  // No inputs: everything is kept.
  EXPECT_EQ(combine_masks(6, {}).num_valid, 6u);
}

TEST(Masks, ThresholdsAreChecked) {
  EXPECT_NO_THROW(MaskThresholds{}.check());
  MaskThresholds t;
  t[Mask::kOcc] = 0.0f;
  EXPECT_THROW(t.check(), InputError);
  t = {};
  t[Mask::kDc] = 1.5f;
  EXPECT_THROW(t.check(), InputError);
  t = {};
  t[Mask::kSsim] = kNaN;
  EXPECT_THROW(combine_masks(1, {}, t), InputError);
  t = {};
  t[Mask::kMb] = 0.0f;
  EXPECT_THROW(t.check(), InputError);
  t[Mask::kMb] = 2.0f * kMaxMotionBoundaryPx;
  EXPECT_THROW(t.check(), InputError);
  t[Mask::kMb] = kMaxMotionBoundaryPx;
  EXPECT_NO_THROW(t.check());
  // The error names the threshold's key and the mask.
  t[Mask::kConf] = 2.0f;
  try {
    t.check();
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("conf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("M_conf"), std::string::npos) << e.what();
  }
}

// The table is what every stage reads: its defaults are the thresholds' defaults, its channels
// the first channels of a baked pair's masks, and the rejecting side is honoured.
TEST(MaskTable, DefaultsChannelsAndSides) {
  const MaskThresholds defaults;
  for (const MaskSpec& spec : kMasks) {
    EXPECT_EQ(defaults[spec.mask], spec.default_threshold) << spec.label;
    EXPECT_EQ(kMaskChannelNames[static_cast<int>(spec.mask)], spec.channel);
    EXPECT_EQ(spec.flag, "--th-" + std::string(spec.key));
  }
  EXPECT_EQ(kMaskChannelNames[kForegroundChannel], "foreground");
  EXPECT_EQ(kMaskChannelNames[kValidChannel], "valid");
  // The paper's thresholds (Sec. 4.1) and ours for M_mb.
  EXPECT_EQ(defaults[Mask::kOcc], 0.3f);
  EXPECT_EQ(defaults[Mask::kSsim], 0.1f);
  EXPECT_EQ(defaults[Mask::kConf], 0.3f);
  EXPECT_EQ(defaults[Mask::kDc], 0.01f);
  EXPECT_EQ(defaults[Mask::kMb], 3.0f);
  MaskSpec above = kMasks[0], below = kMasks[0];
  below.reject = Reject::kAtOrBelow;
  EXPECT_TRUE(mask_keeps(above, 0.2f, 0.3f));
  EXPECT_FALSE(mask_keeps(above, 0.3f, 0.3f));
  EXPECT_FALSE(mask_keeps(below, 0.3f, 0.3f));
  EXPECT_TRUE(mask_keeps(below, 0.4f, 0.3f));
  EXPECT_FALSE(mask_keeps(above, kNaN, 0.3f));
  EXPECT_FALSE(mask_keeps(below, kNaN, 0.3f));
}

}  // namespace
}  // namespace adf::bake
