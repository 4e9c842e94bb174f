// adf validate MODEL [--out DIR]: the labels of the model's held-out photo pairs against the real
// photos (adf/app/validate_job.h).
#include <memory>

#include "adf/app/validate_job.h"
#include "command.h"
#include "job_options.h"

namespace adf::cli {
namespace {

struct ValidateArgs {
  std::string model;
  std::string out;
  validate::ValidationOptions options;
};

void setup(CLI::App& parent) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* cmd = parent.add_subcommand(
      "validate", "Check a model's labels against real held-out photos (warp one onto the other)");
  cmd->add_option("MODEL", args->model, "Model folder (trained with --holdout-pairs K)")->required();
  cmd->add_option("--out", args->out, "Folder for validation.json and the images (default: MODEL/validation)");
  add_validate_options(*cmd, args->options);
  cmd->callback([args] {
    const std::filesystem::path model(args->model);
    app::run_validate_job(model, args->out.empty() ? model / "validation" : std::filesystem::path(args->out), args->options);
  });
}

ADF_COMMAND(65, setup);

}  // namespace
}  // namespace adf::cli
