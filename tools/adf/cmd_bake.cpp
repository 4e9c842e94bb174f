// adf bake MODEL --out DIR: render pose pairs from a trained model into a flow dataset.
#include <cstdio>
#include <memory>

#include "adf/app/bake_job.h"
#include "adf/bake/dataset_writer.h"
#include "adf/field/model.h"
#include "command.h"
#include "job_options.h"

namespace adf::cli {
namespace {

struct BakeArgs {
  std::string model;
  std::string out;
  std::string pairs_file;
  bake::BakeOptions options;
};

void setup(CLI::App& parent) {
  auto args = std::make_shared<BakeArgs>();
  CLI::App* cmd = parent.add_subcommand("bake", "Bake an optical-flow dataset from a trained model");
  cmd->add_option("MODEL", args->model, "Model folder (model.adf)")->required();
  cmd->add_option("--out", args->out, "Dataset folder to write")->required();
  bake_option_schema().add_to(*cmd, args->options);
  add_pairs_file_option(*cmd, args->pairs_file);
  cmd->callback([args] {
    if (!args->pairs_file.empty()) args->options.pairs_file = args->pairs_file;
    app::run_bake_job(args->model, args->out, args->options);
  });
}

ADF_COMMAND(60, setup);

}  // namespace
}  // namespace adf::cli
