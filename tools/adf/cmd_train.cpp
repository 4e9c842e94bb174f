// adf train SCENE --out MODEL: fit the radiance field on the CPU.
#include <memory>

#include "command.h"
#include "train_job.h"

namespace adf::cli {
namespace {

void setup(CLI::App& parent) {
  auto job = std::make_shared<TrainJob>();
  CLI::App* cmd = parent.add_subcommand("train", "Train the radiance field of a scene on the CPU");
  cmd->add_option("SCENE", job->scene, "Scene: transforms.json (or its folder) or a COLMAP model")->required();
  cmd->add_option("--out", job->out, "Model folder to write (model.adf, metrics.json)")->required();
  auto* steps = cmd->add_option("--steps", job->train.steps, "Optimiser steps");
  auto* minutes = cmd->add_option("--minutes", job->train.minutes, "Wall-clock training budget (default 5)");
  steps->excludes(minutes);
  cmd->add_option("--downscale", job->downscale, "Integer image downscale")->check(CLI::PositiveNumber);
  cmd->add_option("--holdout", job->train.holdout, "Keep every K-th view out of training and report test_psnr");
  cmd->add_option("--holdout-pairs", job->train.holdout_pairs,
                  "Keep two neighbouring photos out of every K (capture order) for adf validate (0: none)");
  cmd->add_option("--seed", job->train.seed, "Random seed");
  cmd->add_flag("--skip-missing-images", job->skip_missing, "Drop views whose image file is missing");
  cmd->add_option("--threads", job->train.threads, "Worker threads (0: all cores)");
  cmd->add_option("--distortion", job->train.distortion_weight, "Distortion-loss weight (mip-NeRF 360), 0 = off")
      ->capture_default_str();
  cmd->add_option("--batch-samples", job->train.target_samples_per_step, "Target samples per step");
  cmd->add_option("--levels", job->field.n_levels, "Hash-grid levels");
  cmd->add_option("--log2-table", job->field.log2_hashmap_size, "log2 of the hash-table size per level");
  cmd->add_option("--lr", job->train.adam.learning_rate, "Adam learning rate");
  cmd->add_option("--occupancy-warmup", job->train.occupancy_warmup_steps,
                  "Steps before the first occupancy-grid update (until then every cell is marched)")
      ->capture_default_str();
  cmd->add_flag("!--fixed-background", job->train.random_background,
                "RGBA images: composite over the fixed background colour (default: a random colour per ray)");
  add_stop_rule_options(*cmd, job->train.stop);
  cmd->callback([job, steps, minutes] {
    if (steps->count() == 0 && minutes->count() == 0) job->train.minutes = 5.0;
    run_train_job(*job);
  });
}

ADF_COMMAND(30, setup);

}  // namespace
}  // namespace adf::cli
