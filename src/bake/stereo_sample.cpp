#include "adf/bake/stereo_sample.h"

#include <cmath>
#include <limits>

#include "adf/bake/masks.h"
#include "adf/bake/warp.h"
#include "adf/core/error.h"
#include "adf/core/random.h"

namespace adf::bake {
namespace {

std::vector<std::uint8_t> finite_values(const std::vector<float>& values) {
  std::vector<std::uint8_t> has(values.size());
  for (std::size_t p = 0; p < values.size(); ++p) has[p] = std::isfinite(values[p]) ? 1 : 0;
  return has;
}

DisparityMap disparity_of(const ImageF& depth_z, double fx, double baseline, std::vector<std::uint8_t> valid) {
  DisparityMap d(depth_z.width, depth_z.height, false);
  disparity_from_depth(depth_z.data, fx, baseline, d.disparity_px);
  d.valid = std::move(valid);
  return d;
}

}  // namespace

std::vector<std::uint8_t> right_view_validity(int width, int height, const std::vector<float>& depth_left,
                                              const std::vector<float>& depth_right,
                                              const std::vector<float>& disparity_right,
                                              const MaskThresholds& thresholds) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  ADF_CHECK(depth_left.size() == n && depth_right.size() == n && disparity_right.size() == n,
            "right_view_validity: sizes differ");
  DisparityMap right(width, height, false);
  right.disparity_px = disparity_right;
  const FlowField to_left = disparity_flow(right, 1.0f);  // (+d_R, 0)
  ImageF left_depth(width, height, 1);
  left_depth.data = depth_left;
  const WarpResult left_at = warp_bilinear(left_depth, to_left);
  std::vector<float> z_left(n), m_dc(n), m_mb(n);
  std::vector<std::uint8_t> in_frame(n);
  for (std::size_t p = 0; p < n; ++p) {
    in_frame[p] = left_at.valid[p];
    z_left[p] = left_at.valid[p] ? left_at.image.data[p] : std::numeric_limits<float>::quiet_NaN();
  }
  depth_consistency_map(z_left, depth_right, m_dc);
  motion_boundary_map(width, height, to_left.uv, finite_values(disparity_right), m_mb);
  const MaskInputs inputs = MaskInputs{}.with(Mask::kDc, m_dc).with(Mask::kMb, m_mb).with_in_frame(in_frame);
  return combine_masks(n, inputs, thresholds).valid;
}

BakedStereo bake_stereo(const PairRenderer& renderer, const Camera& camera, const StereoPair& sample,
                        const BakePairOptions& options, BakeStageTimes* times) {
  BakePairOptions pair_options = options;
  pair_options.num_foreground = 0;
  Pcg32 unused;  // no foreground: bake_pair draws nothing
  static const Image8 kNoTexture;
  BakedStereo out;
  out.pair = bake_pair(renderer, camera, sample.pair, kNoTexture, unused, pair_options, times);
  const int w = camera.width, h = camera.height;
  out.left = disparity_of(out.pair.depth_i, camera.fx, sample.baseline, out.pair.flow.valid);
  out.right = disparity_of(out.pair.depth_j, camera.fx, sample.baseline, {});
  out.has_left = finite_values(out.left.disparity_px);
  out.has_right = finite_values(out.right.disparity_px);
  out.right.valid = right_view_validity(w, h, out.pair.depth_i.data, out.pair.depth_j.data, out.right.disparity_px,
                                        options.thresholds);
  return out;
}

}  // namespace adf::bake
