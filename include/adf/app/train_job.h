#pragma once
// Training a scene into a model folder (model.adf + metrics.json), with a progress line: the
// job `adf run` performs as its first stage (the same steps and metrics as `adf train`).
#include <filesystem>
#include <string>
#include <vector>

#include "adf/core/scene.h"
#include "adf/field/field_config.h"
#include "adf/field/train_options.h"

namespace adf::app {

struct TrainJob {
  std::string scene;
  std::string out;  // model folder
  // Integer image downscale; 0 (auto, the default of adf train and adf run): auto_downscale of
  // the scene's largest camera (SceneLoadOptions::max_view_pixels).
  int downscale = 1;
  bool skip_missing = false;
  field::TrainOptions train;
  field::FieldConfig field;
  // Wall-clock minutes of training at which a copy of the model is saved as its own model
  // folder, OUT/snapshots/<m>min (model.adf, metrics.json), that adf extract, adf validate and
  // adf bake read as they read OUT: one long run then gives the models of every shorter budget
  // (training has no schedule that depends on the budget). Ascending, > 0; empty: none.
  std::vector<double> snapshot_minutes;

  void check() const;  // InputError naming the bad option
};

void run_train_job(const TrainJob& job);

// The most pixels a training view has under --downscale auto: about the 400x300 of the synth
// scenes and the fox at downscale 4 (480x270), the sizes whose labels docs/benchmarks.md
// measures; larger photos cost training steps and bake time without better labels at that budget.
inline constexpr long kAutoDownscalePixels = 160000;
// --downscale auto's factor for a width x height image (core's smallest_downscale with
// kAutoDownscalePixels): 1920x1080 -> 4, 1280x720 -> 3, 800x533 -> 2, 400x300 -> 1.
inline int auto_downscale(int width, int height) { return smallest_downscale(width, height, kAutoDownscalePixels); }

// OUT/snapshots/<m>min of a snapshot at `minutes` ("snapshots/4min", "snapshots/0.5min").
std::filesystem::path snapshot_dir(const std::filesystem::path& out, double minutes);

// adf train's defaults: 5 minutes, auto downscale, no held-out views or pairs.
TrainJob default_training();
// adf run's: at most 8 minutes, auto downscale, two photos out of every 16 held out for the validation.
TrainJob default_run_training();

}  // namespace adf::app
