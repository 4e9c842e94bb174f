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

// The stop rule's options (field/stop_rule.h) that adf train, adf run and adf batch share:
// --no-stop-rule, --stop-min-gain, --stop-min-minutes, --stop-check-minutes.
OptionSchema<field::StopRuleOptions> stop_rule_option_schema();
void add_stop_rule_options(CLI::App& cmd, field::StopRuleOptions& stop);

}  // namespace adf::cli
