#pragma once
// A trained scene: the radiance field, its occupancy grid, the marching settings, the scene
// normalisation and the training cameras. This is what MODEL/model.adf holds and what training
// updates; the renderers read a RenderModel built from it (render_model.h).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/pose.h"
#include "adf/field/holdout.h"
#include "adf/field/occupancy_grid.h"
#include "adf/field/radiance_field.h"
#include "adf/field/ray_marcher.h"

namespace adf::field {

// A training camera, kept so that later stages (bake) can place new poses around them.
struct ModelView {
  std::string name;
  int camera_index = 0;
  Rigid3d cam_from_world;  // input world frame
  bool holdout = false;    // kept out of training
};

struct Model {
  explicit Model(const FieldConfig& config = {}, const OccupancyGridOptions& occupancy_options = {});

  RadianceField field;
  OccupancyGrid occupancy;
  RayMarchOptions march;
  Sim3d work_from_world;                 // scene normalisation (core/normalization.h)
  Eigen::Vector3f background = Eigen::Vector3f::Zero();  // colour behind the last sample
  std::vector<Camera> cameras;           // at the training resolution
  std::vector<ModelView> views;
  // Pairs of held-out neighbouring photos for `adf validate` (holdout.h; indices into views).
  std::vector<HoldoutPair> holdout_pairs;
  // The scene training read, as an absolute path (older models: the SCENE argument as given).
  std::string scene_source;
  int downscale = 1;                     // of the training images relative to the input
  std::int64_t steps = 0;                // optimiser steps taken

  // sigma (1 / working units) at n positions of the working frame (xyz interleaved);
  // thread-safe.
  void density_work(const float* positions_work, int n, float* sigma_out) const;
  DensityFn density_fn() const;
};

// MODEL/model.adf. save_model creates the folder; both throw InputError for bad input
// (a folder without a checkpoint, another format version, a truncated or corrupt file).
std::filesystem::path model_checkpoint_path(const std::filesystem::path& model_dir);
void save_model(const std::filesystem::path& model_dir, const Model& model);
Model load_model(const std::filesystem::path& model_dir);

}  // namespace adf::field
