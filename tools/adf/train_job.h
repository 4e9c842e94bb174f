#pragma once
// Training a scene into a model folder (model.adf + metrics.json), with a progress line: the
// job `adf run` performs as its first stage (the same steps and metrics as `adf train`).
#include <CLI/CLI.hpp>
#include <string>

#include "adf/field/field_config.h"
#include "adf/field/trainer.h"
#include "option_schema.h"

namespace adf::cli {

struct TrainJob {
  std::string scene;
  std::string out;  // model folder
  int downscale = 1;
  bool skip_missing = false;
  field::TrainOptions train;
  field::FieldConfig field;
};

void run_train_job(const TrainJob& job);

// adf train's defaults: 5 minutes, no held-out views or pairs.
TrainJob default_training();
// adf run's: 3 minutes, two photos out of every 16 held out for the validation.
TrainJob default_run_training();

// The training options of adf train, adf run and adf batch (one definition): --steps |
// --minutes, --downscale, --skip-missing-images, --holdout, --holdout-pairs, --batch-samples,
// --distortion, --levels, --log2-table, --lr, --occupancy-warmup, --fixed-background and the
// stop rule's. Not --seed and --threads, which adf run shares among its stages. Declared:
// --steps excludes --minutes; --minutes is forwarded only without --steps.
OptionSchema<TrainJob> train_option_schema();
void add_train_options(CLI::App& cmd, TrainJob& job);

// The stop rule's options (field/stop_rule.h) that adf train, adf run and adf batch share:
// --no-stop-rule, --stop-min-gain, --stop-min-minutes, --stop-check-minutes.
OptionSchema<field::StopRuleOptions> stop_rule_option_schema();
void add_stop_rule_options(CLI::App& cmd, field::StopRuleOptions& stop);

}  // namespace adf::cli
