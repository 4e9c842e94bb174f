#pragma once
// Camera pairs to bake (frame i, frame j), sampled around the training cameras of a model or
// read from a pairs file. Poses are cam_from_world in the model's input world frame (OpenCV
// axes, input units); sampling happens in the working frame (training cameras within radius 1
// of the origin, the normalisation's focus point) and is converted back.
//
// Sampling pair k (all draws from Pcg32(seed, k), so pairs do not depend on each other):
//  1. pick a training view uniformly; its centre moves by a uniform offset in a ball of radius
//     position_jitter (working units);
//  2. camera i looks at the origin, its direction tilted by up to look_jitter_deg, with the
//     training view's "down" axis as reference and a roll uniform in [-roll_deg, roll_deg];
//  3. camera j = camera i rotated by an angle uniform in [min_rotation_deg, max_rotation_deg]
//     about a uniform random axis, its centre moved by a uniform random direction times a length
//     uniform in [min_translation, max_translation] (working units);
//  4. overlap = share of a overlap_grid x overlap_grid grid of frame-i rays whose midpoint
//     point (render_rays) lands in front of camera j and inside frame j. Below min_overlap the
//     pair is redrawn (up to max_attempts); if no draw passes, the draw with the largest overlap
//     is kept (its overlap is reported).
// Both cameras share the intrinsics `camera` (pinhole, see bake_pair.h).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/pose.h"
#include "adf/field/model.h"
#include "adf/field/render_model.h"

namespace adf::bake {

struct PosePairOptions {
  double position_jitter = 0.1;
  double look_jitter_deg = 4.0;
  double roll_deg = 5.0;
  double min_rotation_deg = 0.5, max_rotation_deg = 6.0;
  double min_translation = 0.01, max_translation = 0.12;
  double min_overlap = 0.3;
  int max_attempts = 32;
  int overlap_grid = 16;
  void check() const;  // InputError naming the option
};

struct PosePair {
  Rigid3d cam_from_world_i, cam_from_world_j;  // input world frame
  int source_view = -1;  // training view the pair was sampled around (or view i of a pairs file)
  int view_j = -1;       // pairs file: view j; -1 otherwise
  double overlap = -1.0; // estimated as in step 4 (-1: not estimated, pairs files)
};

// Share of frame-i grid rays that land inside frame j (step 4).
double estimate_overlap(const field::RenderModel& model, const Camera& camera,
                        const Rigid3d& cam_from_world_i, const Rigid3d& cam_from_world_j, int grid);

PosePair sample_pose_pair(const field::RenderModel& model, const Camera& camera, std::uint64_t seed,
                          std::uint64_t index, const PosePairOptions& options = {});

// Pairs file (JSON): an array whose entries are either {"i": 3, "j": 7} (training-view indices
// into model.views) or {"cam_from_world_i": 4x4, "cam_from_world_j": 4x4} (row-major nested
// arrays, input world frame, OpenCV axes). InputError names the file and entry on any problem.
std::vector<PosePair> read_pairs_file(const std::filesystem::path& path, const field::Model& model);

}  // namespace adf::bake
