#pragma once
// `adf validate`: labels checked against real photos the field never saw.
//
// For each held-out pair (i, j) of the model (holdout.h), the labels are baked at the two
// photos' own poses and intrinsics exactly as `adf bake` bakes a pair (bake_pair: the same
// renderer, render occupancy, masks and thresholds; no foreground), each photo is undistorted to
// its pinhole bake camera (undistort.h), a classical flow is computed from the two photos alone
// (classical_flow.h), and the pair is scored (pair_validation.h). Overall figures pool every
// pair's pixels (pixel-weighted means, medians over the pooled pixels; PSNR from the pooled
// squared error).
//
// Both frames are baked at one output size: width x height, or view i's training resolution;
// each view's K is scaled to it (bake_camera), so per-frame intrinsics stay each photo's own.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "adf/bake/bake_pair.h"
#include "adf/bake/pair_renderer.h"
#include "adf/field/model.h"
#include "adf/geometry/triangle_mesh.h"
#include "adf/validate/classical_flow.h"
#include "adf/validate/pair_validation.h"

namespace adf::validate {

struct ValidationOptions {
  int max_pairs = 0;           // validate the first N held-out pairs (0: all)
  int width = 0, height = 0;   // output size (0 x 0: view i's training resolution)
  bake::BakePairOptions bake;  // thresholds and AO margin; num_foreground must be 0
  bake::RendererChoice renderer = bake::RendererChoice::Auto;
  bake::HybridBakeOptions hybrid;
  int occupancy_refine = 2;    // as adf bake's --occupancy-refine
  bool fp32_mlp = false;       // as adf bake's --fp32-mlp
  ClassicalFlowOptions classical;
  ValidationOptions();         // bake.num_foreground = 0
  void check() const;          // InputError naming the option
};

struct PairValidation {
  int index = 0;               // in the model's held-out pairs
  int view_i = -1, view_j = -1;
  std::string name_i, name_j;
  std::filesystem::path photo_i, photo_j;
  bool consecutive = false;    // j is i's successor in capture order (holdout.h)
  double estimated_motion_px = 0.0;  // from the poses, at the training resolution (holdout.h)
  double baseline = 0.0;       // camera centre distance, input units
  int width = 0, height = 0;
  ValidationMetrics metrics;
  ValidationSums sums;         // not in validation.json
  PairImages images;           // written beside validation.json
};

struct ValidationReport {
  std::string model;           // the model folder validated
  std::string scene;           // its scene (Model::scene_source)
  std::string renderer;        // "field" or "hybrid"
  std::string mlp_precision;   // "bf16" or "fp32"
  ValidationOptions options;
  std::vector<PairValidation> pairs;
  ValidationMetrics overall;
  double seconds = 0.0;
};

struct ValidationProgress {
  int done = 0, total = 0;
  double elapsed_seconds = 0.0;
};

// The photo of each held-out pair view, found through model.scene_source. InputError naming the
// model when it holds no held-out pairs, and naming the photo when one is missing. trained: as
// trained; validate_model turns it into the field::RenderModel the renderers read, as adf bake
// does (options.occupancy_refine, options.fp32_mlp): move it in when it is not needed afterwards.
ValidationReport validate_model(field::Model trained, const std::filesystem::path& model_dir,
                                const TriangleMesh* mesh_world, const ValidationOptions& options,
                                const std::function<void(const ValidationProgress&)>& progress = {});

// One pair from its parts (what validate_model does for each pair after finding the photos):
// photos at their own resolution with their cameras there (photo_camera_*), the bake cameras.
PairValidation validate_pair(const bake::PairRenderer& renderer, const Image8& photo_i, const Camera& photo_camera_i,
                             const Image8& photo_j, const Camera& photo_camera_j, const Camera& camera_i,
                             const Camera& camera_j, const Rigid3d& cam_from_world_i, const Rigid3d& cam_from_world_j,
                             const ValidationOptions& options);

}  // namespace adf::validate
