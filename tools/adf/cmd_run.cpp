// adf run SCENE --out DIR: train into DIR/model, extract DIR/model/mesh.ply, then bake into
// DIR/dataset. A stage whose output is complete (model.adf, mesh.ply) is skipped on a re-run;
// the bake resumes per pair.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "adf/field/model.h"
#include "bake_job.h"
#include "command.h"
#include "extract_job.h"
#include "train_job.h"

namespace adf::cli {
namespace {

struct RunArgs {
  TrainJob train;
  std::string out;
  std::string pairs_file;
  bake::BakeOptions bake;
};

void run(RunArgs& args) {
  const std::filesystem::path out(args.out);
  args.train.out = (out / "model").string();
  args.train.train.seed = args.bake.seed;
  if (std::filesystem::exists(field::model_checkpoint_path(args.train.out))) {
    std::fprintf(stderr, "adf run: [1/3] train: %s exists, skipped\n",
                 field::model_checkpoint_path(args.train.out).string().c_str());
  } else {
    std::fprintf(stderr, "adf run: [1/3] train %s (%.1f min)\n", args.train.scene.c_str(), args.train.train.minutes);
    run_train_job(args.train);
  }
  const std::filesystem::path mesh = std::filesystem::path(args.train.out) / "mesh.ply";
  if (std::filesystem::exists(mesh)) {
    std::fprintf(stderr, "adf run: [2/3] extract: %s exists, skipped\n", mesh.string().c_str());
  } else {
    std::fprintf(stderr, "adf run: [2/3] extract the mesh -> %s\n", mesh.string().c_str());
    run_extract_job(args.train.out, mesh, ModelMeshOptions{});
  }
  std::fprintf(stderr, "adf run: [3/3] bake %d pairs into %s\n", args.bake.pairs, (out / "dataset").string().c_str());
  if (!args.pairs_file.empty()) args.bake.pairs_file = args.pairs_file;
  run_bake_job(args.train.out, (out / "dataset").string(), args.bake);
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<RunArgs>();
  args->train.train.minutes = 3.0;
  CLI::App* cmd = parent.add_subcommand("run", "Train and bake a flow dataset in one command");
  cmd->add_option("SCENE", args->train.scene, "Scene: transforms.json (or its folder) or a COLMAP model")->required();
  cmd->add_option("--out", args->out, "Output folder (model/, dataset/)")->required();
  cmd->add_option("--minutes", args->train.train.minutes, "Training budget in minutes (default 3)");
  cmd->add_option("--downscale", args->train.downscale, "Integer image downscale")->check(CLI::PositiveNumber);
  cmd->add_flag("--skip-missing-images", args->train.skip_missing, "Drop views whose image file is missing");
  add_bake_options(*cmd, args->bake, args->pairs_file);
  cmd->callback([args] { run(*args); });
}

ADF_COMMAND(70, setup);

}  // namespace
}  // namespace adf::cli
