#pragma once
// Rectified stereo pairs to bake (adf bake --stereo): a left camera sampled as a flow pair's
// frame i (pose_pairs.h, sample_work_from_cam_i) and a right camera translated along the left
// camera's x axis by a baseline b, with the same intrinsics and orientation. Rectified by
// construction: a point at z-depth Z in the left camera, (X, Y, Z), is (X - b, Y, Z) in the right
// one, so it projects to the same row in both views and its disparity is
//   d = u_left - u_right = fx * b / Z   (px; fx px, b and Z input units),
// the flow left -> right being (-d, 0).
//
// Sampling sample k, attempt a (streams k + a * kStereoAttemptStride, so samples do not depend
// on each other):
//  1. the left camera: frame i of one draw of sample_pose_pair (pose_pairs.h steps 1-2: a
//     training view, jittered, looking at the origin) from that stream; attempt 0's is flow pair
//     k's first frame i;
//  2. b uniform in [baseline.min, baseline.max], in input units, or times the camera radius
//     (the farthest training camera's distance from the focus point, the working frame's unit)
//     for a range given as fractions of it; drawn from the stream + kStereoBaselineStream;
//  3. overlap = estimate_overlap (pose_pairs.h step 4); below min_overlap the sample is redrawn
//     (up to max_attempts), else the draw with the largest overlap is kept.
#include <cstdint>
#include <string>

#include "adf/bake/pose_pairs.h"
#include "adf/core/camera.h"
#include "adf/field/render_model.h"

namespace adf::bake {

// A baseline range, in input units or in camera radii. Text: "MIN:MAX" (input units) or
// "MINr:MAXr" (fractions of the camera radius), e.g. "0.02r:0.08r"; 0 < MIN <= MAX.
struct BaselineRange {
  double min = 0.0, max = 0.0;
  bool radius_fraction = false;
};
// InputError naming `where` (e.g. "--baseline") unless `text` is such a range.
BaselineRange parse_baseline_range(const std::string& text, const std::string& where);

// The default baseline range: 2-8% of the camera radius; docs/cli.md (--stereo) gives the
// disparities it yields on the default synth scene and compares them with KITTI's and Middlebury's.
inline constexpr const char* kDefaultBaseline = "0.02r:0.08r";

struct StereoOptions {
  bool enabled = false;                    // adf bake --stereo: stereo samples instead of flow pairs
  std::string baseline = kDefaultBaseline;  // --baseline, parse_baseline_range's text
  void check() const;                      // InputError naming --baseline
};

// Streams of the draws (Pcg32(seed, stream)): apart from the flow pairs' (k) and their
// foreground's (k + 2^32) for any k below 2^32.
inline constexpr std::uint64_t kStereoAttemptStride = std::uint64_t{1} << 40;
inline constexpr std::uint64_t kStereoBaselineStream = std::uint64_t{1} << 33;

struct StereoPair {
  PosePair pair;          // cam_from_world_i: the left camera, cam_from_world_j: the right camera
  double baseline = 0.0;  // b, input units
};

// The right camera of a left one: the same orientation, its centre baseline (input units) along
// the left camera's x axis.
Rigid3d right_cam_from_world(const Rigid3d& left_cam_from_world, double baseline);

// The camera radius in input units: the farthest training camera's distance from the focus point.
double camera_radius(const field::RenderModel& model);

StereoPair sample_stereo_pair(const field::RenderModel& model, const Camera& camera, std::uint64_t seed,
                              std::uint64_t index, const BaselineRange& baseline,
                              const PosePairOptions& options = {});

}  // namespace adf::bake
