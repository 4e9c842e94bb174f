// adf bake MODEL --out DIR: render pose pairs from a trained model into a flow dataset.
#include <cstdio>
#include <memory>

#include "adf/bake/dataset_writer.h"
#include "adf/field/model.h"
#include "bake_job.h"
#include "command.h"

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
  add_bake_options(*cmd, args->options, args->pairs_file);
  cmd->callback([args] {
    if (!args->pairs_file.empty()) args->options.pairs_file = args->pairs_file;
    run_bake_job(args->model, args->out, args->options);
  });
}

ADF_COMMAND(60, setup);

}  // namespace
}  // namespace adf::cli
