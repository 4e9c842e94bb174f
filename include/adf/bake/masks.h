#pragma once
// The paper's credibility masks (Sec. 3.2-3.3, Eq. 9-16) as pure functions over per-pixel arrays.
//
// Metrics (larger = worse):
//  - AO_occ: ambient occlusion along frame j's ray up to the depth Z_i' (from the field); the
//    pixel is occluded (M_occ = 1) when AO_occ >= occ, so it is kept when AO_occ < occ;
//  - M_ssim = 1 - SSIM(I_i, I_i') (ssim.h);
//  - M_conf = (t_h - t_l) / (t_h + t_l), t_l and t_h the ray depths where the accumulated weight
//    reaches 0.1 and 0.9 (radiance-field confidence, Eq. 12-13);
//  - M_dc = |Z_j' - Z_i'| / (Z_j' + Z_i'), Z_j' frame j's rendered depth at p_i' (Eq. 16);
//  - M_mb (motion boundary, ours, not the paper's): the largest difference in px between the
//    pixel's flow and a 4-neighbour's, +inf when a neighbour has no flow value (its ray found no
//    surface). A reconstructed silhouette can sit a fraction of a pixel off the true one in both
//    views alike, which none of the paper's masks sees; a pixel whose neighbour's flow differs by
//    more than the threshold would carry that difference as its error had the boundary moved
//    by one pixel, so it is rejected.
// The label is kept when every metric given is on its keeping side of its threshold (strictly,
// Eq. M^th; mask_table.h has the thresholds, defaults and sides) and the pixel's flow target is
// in frame. NaN or undefined metrics (non-positive depth sums) count as failures: confidence()
// and depth_consistency() return 1 for them.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "adf/bake/mask_table.h"

namespace adf::bake {

// M_conf for one ray; 1 (worst) when t_h + t_l <= 0 or a value is not finite.
float confidence(float t_low, float t_high);
// M_dc for one pixel; 1 (worst) when the depths are not finite or their sum is <= 0.
float depth_consistency(float depth_z_j, float depth_z_i);

// M_mb of every pixel of a width x height flow field (interleaved u, v px, row-major); has_flow:
// 1 = the pixel has a flow value. NaN for a pixel without one.
void motion_boundary_map(int width, int height, std::span<const float> flow_uv,
                         std::span<const std::uint8_t> has_flow, std::span<float> m_mb);

// Element-wise over arrays of the same length.
void confidence_map(std::span<const float> t_low, std::span<const float> t_high, std::span<float> m_conf);
void depth_consistency_map(std::span<const float> depth_z_j, std::span<const float> depth_z_i,
                           std::span<float> m_dc);

// Per-pixel inputs; an empty span leaves that test out. in_frame: 1 = the flow target lies in
// frame j (e.g. DepthReprojection::flow.valid).
struct MaskInputs {
  std::array<std::span<const float>, kNumMasks> metrics = {};  // by Mask
  std::span<const std::uint8_t> in_frame = {};
  std::span<const float>& operator[](Mask m) { return metrics[static_cast<int>(m)]; }
  // For building inputs in one expression: MaskInputs{}.with(Mask::kConf, m_conf).
  MaskInputs& with(Mask m, std::span<const float> metric) {
    (*this)[m] = metric;
    return *this;
  }
  MaskInputs& with_in_frame(std::span<const std::uint8_t> target_in_frame) {
    in_frame = target_in_frame;
    return *this;
  }
};

struct MaskResult {
  std::vector<std::uint8_t> valid;     // 1 = keep the label
  std::vector<std::uint8_t> rejected;  // OR of mask_bit(m) and kRejectOutOfFrame, 0 when valid
  std::size_t num_valid = 0;
  std::array<std::size_t, kNumMasks> num_rejected_by = {};  // by Mask
  std::size_t num_out_of_frame = 0;
};

MaskResult combine_masks(std::size_t num_pixels, const MaskInputs& inputs, const MaskThresholds& thresholds = {});

}  // namespace adf::bake
