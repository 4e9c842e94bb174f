#pragma once
// One baked stereo sample (adf bake --stereo): a rectified pair (stereo_pairs.h) baked as a flow
// pair whose frame j is the right camera (bake_pair.h, without foreground pieces), so that the
// flow left -> right is (-d, 0) and every flow mask keeps its meaning for the left view:
//  - AO_occ: along the right camera's ray to the left view's point (occluded in the right view);
//  - M_ssim: 1 - SSIM of the left image and the right image warped to the left by the disparity;
//  - M_conf: the left ray's weight quantiles;
//  - M_dc: left/right depth consistency, |Z_R(x - d) - Z_L| / (Z_R(x - d) + Z_L) (the point's
//    z-depth is the same in both cameras of a rectified pair);
//  - M_mb: the disparity boundary, the largest |d - d_neighbour| over the 4 neighbours (px).
// Disparities d = fx * b / Z from each view's own midpoint depth (disparity.h).
// The right view's validity (right_view_validity): its disparity lands in the left frame, passes
// the left/right check (M_dc with the roles swapped: the left depth sampled at x + d_R against
// Z_R, the classical stereo consistency check that rejects the right view's occluded pixels) and
// the disparity boundary test (M_mb of the right disparity), at the left view's thresholds. The
// right view has no AO_occ, M_ssim or M_conf of its own (a second AO march would double the
// bake's cost).
#include <cstdint>
#include <vector>

#include "adf/bake/bake_pair.h"
#include "adf/bake/disparity.h"
#include "adf/bake/mask_table.h"
#include "adf/bake/pair_renderer.h"
#include "adf/bake/stereo_pairs.h"
#include "adf/core/camera.h"

namespace adf::bake {

struct BakedStereo {
  BakedPair pair;             // frame i = left, frame j = right; pair.masks: the left view's masks
  DisparityMap left, right;   // final validity (left: pair.flow.valid; right: right_view_validity)
  std::vector<std::uint8_t> has_left, has_right;  // 1 where a disparity value exists (finite depth > 0)
};

// The right view's validity: see above. depth_left, depth_right: z-depths of a width x height
// rectified pair (input units), disparity_right: fx * b / depth_right.
std::vector<std::uint8_t> right_view_validity(int width, int height, const std::vector<float>& depth_left,
                                              const std::vector<float>& depth_right,
                                              const std::vector<float>& disparity_right,
                                              const MaskThresholds& thresholds);

// options.num_foreground is ignored (no pieces). camera: both views' pinhole camera.
BakedStereo bake_stereo(const PairRenderer& renderer, const Camera& camera, const StereoPair& sample,
                        const BakePairOptions& options, BakeStageTimes* times = nullptr);

}  // namespace adf::bake
