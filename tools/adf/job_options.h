#pragma once
// The command-line options of the jobs (adf/app/*_job.h), each defined once as an OptionSchema
// (option_schema.h) that declares it to CLI11 and renders it back as arguments: adf batch
// forwards every adf run option to each scene's adf run with the same definition.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "adf/app/pose_job.h"
#include "adf/app/run_job.h"
#include "adf/app/train_job.h"
#include "adf/bake/dataset_writer.h"
#include "adf/field/stop_rule.h"
#include "adf/validate/validation.h"
#include "option_schema.h"

namespace adf::cli {

// The stop rule's options (field/stop_rule.h) that adf train, adf run and adf batch share:
// --no-stop-rule, --stop-min-gain, --stop-min-minutes, --stop-check-minutes.
OptionSchema<field::StopRuleOptions> stop_rule_option_schema();

// The training options of adf train, adf run and adf batch: --steps | --minutes, --downscale,
// --skip-missing-images, --holdout, --holdout-pairs, --batch-samples, --distortion, --levels,
// --log2-table, --lr, --occupancy-warmup, --fixed-background, --fp32-training and the stop rule's. Not --seed and
// --threads, which adf run shares among its stages. Declared: --steps excludes --minutes;
// --minutes is forwarded only without --steps. The defaults are the job's
// (app::default_training, app::default_run_training).
OptionSchema<app::TrainJob> train_option_schema();
void add_train_options(CLI::App& cmd, app::TrainJob& job);

// The pose options of `adf pose`, `adf run` and `adf batch`: --matcher, --camera-model,
// --max-image-size, --min-inliers, --min-registered, --first-octave, --max-features, --overlap,
// --no-quadratic-overlap, --ba-global-ratio, --ba-global-iterations. `prefix` starts each
// description ("Photo folders: " where the command also takes posed scenes).
OptionSchema<app::PoseJob> pose_option_schema(const std::string& prefix = "");

// The bake's options for adf bake, adf run and adf batch: --pairs, --seed, --foreground, --width,
// --height, --renderer, --occupancy-refine, --fp32-mlp, --textures, --pairs-in-flight, --stereo,
// --baseline and each mask's threshold (--th-occ, ...). Not --pairs-file, which names one scene's poses.
OptionSchema<bake::BakeOptions> bake_option_schema();
// --pairs-file (adf bake, adf run).
void add_pairs_file_option(CLI::App& cmd, std::string& pairs_file);

// The options of `adf run`, also those of `adf batch`: the training's (as adf train's),
// --no-validate, --threads, --mesh-resolution, --mesh-threshold, --mesh-no-color, the pose's and
// the bake's. adf run adds --pairs-file.
OptionSchema<app::RunJob> run_option_schema();
void add_run_options(CLI::App& cmd, app::RunJob& job);
// The `adf run` arguments (after SCENE --out OUT) that reproduce every option of `job`
// (app::BatchJob::run_arguments).
std::vector<std::string> run_arguments(const app::RunJob& job);

// adf validate: --pairs, --width, --height and the render options and thresholds of adf bake.
void add_validate_options(CLI::App& cmd, validate::ValidationOptions& options);

}  // namespace adf::cli
