#pragma once
// One baked pair: frames i and j rendered from the trained scene (PairRenderer: the field path
// or the mesh-guided hybrid path), flow i -> j from frame i's midpoint
// depth, the paper's masks (Sec. 3.2-3.3) and the synthetic moving foreground (Sec. 3.1).
//
//  - The bake camera is pinhole (the model camera's K scaled to the output size, distortion
//    dropped), shared by both frames (or one a frame: the overload with camera_j).
//  - Flow, Z_i' and tau: flow_from_depth on frame i's midpoint z-depth (input units).
//  - AO_occ: 1 - transmittance along the ray from camera j's centre to frame i's 3D point
//    (working frame, occupancy-grid marching, the field's density; PairRenderer::occlusion_ao:
//    the reference or its Embree fast path, hybrid_occlusion.h), integrated up to
//    (1 - ao_margin_frac) of the distance: the sum of weights in front of the point (Eq. occ).
//    The margin keeps the surface's own weight (about half of it lies before the midpoint) from
//    counting as an occluder. Pixels that are out of frame j get AO 1.
//  - M_ssim = 1 - SSIM(I_i, I_j warped to i by the flow) (warp_bilinear).
//  - M_conf from frame i's t_low / t_high.
//  - M_dc: Z_j' = frame j's midpoint z-depth bilinearly sampled at p_i' (warp_bilinear).
//  - M_mb: motion_boundary_map of the background's flow (masks.h).
//  - valid = combine_masks(...) (every metric below its threshold and in frame).
//  - Foreground: `num_foreground` pieces (make_foreground), each textured with a crop of
//    `texture_source` (the caller renders another view of the scene), composited over both
//    frames in order; apply_foreground_flow gives their flow, validity and tau. Where a piece
//    covers frame i (alpha >= 0.5) the mask metrics are set to 0 (its flow is exact); background
//    pixels whose target a piece covers in frame j get AO 1 (occluded). depth_i stays the
//    background's depth.
// All draws (foreground) come from `rng`, in a fixed order.
#include <cstdint>
#include <vector>

#include "adf/bake/flow_field.h"
#include "adf/bake/foreground.h"
#include "adf/bake/masks.h"
#include "adf/bake/pair_renderer.h"
#include "adf/bake/pose_pairs.h"
#include "adf/core/image.h"
#include "adf/core/random.h"
#include "adf/field/render_model.h"

namespace adf::bake {

struct BakePairOptions {
  MaskThresholds thresholds;
  int num_foreground = 2;
  ForegroundOptions foreground;
  double ao_margin_frac = 0.03;
  void check() const;
};


struct BakedPair {
  Image8 frame_i, frame_j;      // with the foreground composited
  FlowField flow;               // final flow with the final validity
  std::vector<std::uint8_t> has_flow;  // 1 where a flow value exists (finite depth or foreground)
  ImageF masks;                        // kMaskChannelNames (mask_table.h): each mask's metric, foreground, valid
  ImageF depth_i, depth_j;      // channel "Z", midpoint z-depth, input units (inf: no surface)
  ImageF tau;                   // channel "tau"
};

// Pinhole bake camera: `camera`'s K scaled to width x height (0 x 0: its own size).
Camera bake_camera(const Camera& camera, int width, int height);

// Wall-clock seconds of bake_pair's stages (the bake benchmark's split).
struct BakeStageTimes {
  double render = 0.0;       // frames i and j
  double reprojection = 0.0; // flow_from_depth and frame i's 3D points
  double occlusion = 0.0;    // AO_occ
  double masks = 0.0;        // warps, SSIM, M_conf, M_dc, combine_masks
  double foreground = 0.0;   // pieces, compositing, outputs
  double total() const { return render + reprojection + occlusion + masks + foreground; }
  BakeStageTimes& operator+=(const BakeStageTimes& o);
};

BakedPair bake_pair(const PairRenderer& renderer, const Camera& camera, const PosePair& pair,
                    const Image8& texture_source, Pcg32& rng, const BakePairOptions& options = {},
                    BakeStageTimes* times = nullptr);
// Frames with their own cameras (camera: frame i's; camera_j: frame j's, e.g. two photos with
// per-frame intrinsics, `adf validate`). Foreground pieces need both of one size.
BakedPair bake_pair(const PairRenderer& renderer, const Camera& camera, const Camera& camera_j, const PosePair& pair,
                    const Image8& texture_source, Pcg32& rng, const BakePairOptions& options = {},
                    BakeStageTimes* times = nullptr);
// The field path (PairRenderer(model)).
BakedPair bake_pair(const field::RenderModel& model, const Camera& camera, const PosePair& pair,
                    const Image8& texture_source, Pcg32& rng, const BakePairOptions& options = {});

// The reference AO_occ per pixel of frame i (see above; field_occlusion_ao); points: frame i's 3D
// points in the input world frame, one per pixel, NaN where there is none (AO 1).
std::vector<float> occlusion_ao(const field::RenderModel& model, const Rigid3d& cam_from_world_j,
                                const std::vector<Eigen::Vector3d>& points_world, double margin_frac);

}  // namespace adf::bake
