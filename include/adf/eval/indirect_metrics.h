#pragma once
// The paper's indirect metrics for pairs without ground truth (Sec. 4.4, Eq. 16-17):
//   S_loss = M_occ * M_ssim,   P_loss = M_occ * |I_i - I_i'|,
// where I_i' is frame j warped to frame i by the flow i -> j (bake/warp.h, bilinear) and
// M_occ keeps the pixels that are not occluded.
//
// Per pair, over the kept pixels (not occluded, and the flow target inside frame j):
//  - S_loss: the mean of M_ssim = 1 - SSIM(I_i, I_i') (bake/ssim.h: Gaussian 11 x 11 window,
//    images in [0, 1], the per-pixel map averaged over RGB);
//  - P_loss: the mean absolute difference of I_i and I_i' in 0..255 units, averaged over RGB
//    (the paper reports ~4-12 on DAVIS).
// Pixels whose target leaves frame j are dropped from both means; in I_i' they take I_i's
// value so that they do not disturb the SSIM windows of their kept neighbours. The flow's own
// validity mask is not consulted (predictions are dense), as for the ground-truth metrics.
#include <cstddef>
#include <cstdint>
#include <span>

#include "adf/bake/flow_field.h"
#include "adf/core/image.h"

namespace adf::eval {

struct IndirectSums {
  std::size_t pixels = 0;      // kept pixels
  double s_loss_sum = 0.0;     // sum of 1 - SSIM
  double p_loss_sum = 0.0;     // sum of |I_i - I_i'| in 0..255 (mean over RGB)
  void add(const IndirectSums& other);
};

// NaN when no pixel is kept.
struct IndirectMetrics {
  std::size_t pixels = 0;
  double s_loss = 0.0;
  double p_loss_255 = 0.0;
};

// frame_i, frame_j and the flow must share a size; occluded (1 = occluded, excluded) is empty or
// has one entry a pixel. InputError on mismatched sizes.
IndirectSums indirect_sums(const Image8& frame_i, const Image8& frame_j, const bake::FlowField& flow_i_to_j,
                           std::span<const std::uint8_t> occluded = {});

IndirectMetrics indirect_metrics_from_sums(const IndirectSums& sums);

}  // namespace adf::eval
