#pragma once
// Training a scene into a model folder (model.adf + metrics.json), with a progress line: the
// job `adf run` performs as its first stage (the same steps and metrics as `adf train`).
#include <string>

#include "adf/field/field_config.h"
#include "adf/field/train_options.h"

namespace adf::app {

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

}  // namespace adf::app
