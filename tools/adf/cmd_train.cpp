// adf train SCENE --out MODEL: fit the radiance field on the CPU.
#include <memory>

#include "adf/app/train_job.h"
#include "command.h"
#include "job_options.h"

namespace adf::cli {
namespace {

void setup(CLI::App& parent) {
  auto job = std::make_shared<app::TrainJob>(app::default_training());
  CLI::App* cmd = parent.add_subcommand("train", "Train the radiance field of a scene on the CPU");
  cmd->add_option("SCENE", job->scene, "Scene: transforms.json (or its folder) or a COLMAP model")->required();
  cmd->add_option("--out", job->out, "Model folder to write (model.adf, metrics.json)")->required();
  add_train_options(*cmd, *job);
  cmd->add_option("--seed", job->train.seed, "Random seed");
  cmd->add_option("--threads", job->train.threads, "Worker threads (0: all cores)");
  cmd->add_option("--snapshot-minutes", job->snapshot_minutes,
                  "Also save the model at these minutes of training, as OUT/snapshots/<m>min (e.g. 1,2,4,8: the "
                  "models of shorter budgets from one run)")
      ->delimiter(',');
  cmd->callback([job] { app::run_train_job(*job); });
}

ADF_COMMAND(30, setup);

}  // namespace
}  // namespace adf::cli
