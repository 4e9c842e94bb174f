#pragma once
// One scene from input to dataset, the job of `adf run` and of each scene of `adf batch`:
// pose (when SCENE is a folder of photos without poses) into OUT/scene, train into OUT/model,
// extract OUT/model/mesh.ply, validate the labels on held-out photo pairs into OUT/validation,
// bake OUT/dataset, then OUT/DONE. Every stage is skipped when its
// output is complete, and each output is complete only when its last file is in place:
//   pose     OUT/scene/sparse/0 (moved in last)       train  OUT/model/metrics.json (after model.adf)
//   extract  OUT/model/occupancy.bin (after mesh.ply)  validate OUT/validation/validation.json (last)
//   bake     per pair (manifest/<id>.json last)
// so a job killed anywhere restarts cleanly. OUT/DONE (JSON with the summary figures) is
// written atomically after everything else.
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "adf/app/pose_job.h"
#include "adf/app/train_job.h"
#include "adf/bake/dataset_writer.h"
#include "adf/field/stop_rule.h"

namespace adf::app {

struct RunJob {
  std::string scene;               // anything load_scene reads, or a folder of photos
  std::filesystem::path out;
  // The training stage's options (train_option_schema); its scene, out, seed and threads are
  // set by the job. Defaults: at most 8 minutes (the stop rule ends earlier on a plateau; the
  // labels of the fox and of both synth seeds still improve from 6 to 8 minutes, docs/benchmarks.md
  // "Label quality" and "Validation"), auto downscale, two neighbouring photos
  // out of every 16 held out for adf validate (field/holdout.h): 1/8 of the views (3 pairs of the
  // fox's 50 photos, 4 of the synth scene's 64).
  TrainJob train = default_run_training();
  bool validate = true;            // false: no held-out pairs, no validation stage
  int threads = 0;                 // all stages (0: all cores)
  int mesh_resolution = 256;       // extraction lattice cells across the box
  float mesh_threshold = 10.0f;    // extraction iso level on density
  bool mesh_colors = true;         // vertex colours (for viewing; the bake does not use them)
  bake::BakeOptions bake;          // bake.seed also seeds training
  PoseJob pose;                    // matcher, camera model, minimum; photos/out are set by the job

  void check() const;  // InputError naming the bad option
};

// OUT/DONE: present exactly when the scene's dataset is complete.
std::filesystem::path done_marker_path(const std::filesystem::path& out);

// The keys of OUT/DONE that adf batch's summary carries for each scene (batch_job.h).
inline constexpr std::array<const char*, 6> kDoneSummaryKeys = {"seconds", "test_psnr",      "train_psnr",
                                                                "pairs",   "valid_fraction", "validation"};

// Runs the stages with progress on stderr; returns the record written to OUT/DONE:
// scene, seconds, stage_seconds, steps, train_psnr, test_psnr (null without held-out views),
// pairs, valid_fraction (mean over the pairs), posed (photos/registered when adf pose ran),
// validation (the overall figures of OUT/validation/validation.json, null when not validated).
nlohmann::json run_job(const RunJob& job);

}  // namespace adf::app
