// adf run SCENE --out DIR: pose (a folder of photos without poses) into DIR/scene, train into
// DIR/model, extract DIR/model/mesh.ply, validate on held-out photos into DIR/validation, bake
// into DIR/dataset, write DIR/DONE. Complete stages
// are skipped on a re-run; the bake resumes per pair (adf/app/run_job.h).
#include <cstdio>
#include <memory>

#include "adf/app/run_job.h"
#include "command.h"
#include "job_options.h"

namespace adf::cli {
namespace {

struct RunArgs {
  app::RunJob job;
  std::string out;
  std::string pairs_file;
};

void setup(CLI::App& parent) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = parent.add_subcommand("run", "Photos or a posed scene in, flow dataset out, in one command");
  cmd->add_option("SCENE", args->job.scene,
                  "Scene: transforms.json (or its folder), a COLMAP model, or a folder of photos to pose")
      ->required();
  cmd->add_option("--out", args->out, "Output folder (scene/ when posed here, model/, dataset/, DONE)")->required();
  add_run_options(*cmd, args->job);  // the bake's options among them
  add_pairs_file_option(*cmd, args->pairs_file);
  cmd->callback([args] {
    args->job.out = args->out;
    if (!args->pairs_file.empty()) args->job.bake.pairs_file = args->pairs_file;
    const nlohmann::json done = app::run_job(args->job);
    std::printf("run complete in %.1f s: %d pairs, mean valid fraction %.3f, train PSNR %.2f dB", done["seconds"].get<double>(),
                done["pairs"].get<int>(), done["valid_fraction"].get<double>(), done["train_psnr"].get<double>());
    if (!done["test_psnr"].is_null()) std::printf(", test PSNR %.2f dB", done["test_psnr"].get<double>());
    const nlohmann::json& v = done["validation"];
    if (v.is_object() && v["warp_error_ratio"].is_number() && v["label_vs_classical_median_px"].is_number())
      std::printf("; validation on %d held-out pairs: warp error %.3fx the classical flow's, median |label - "
                  "classical| %.3f px",
                  v["pairs"].get<int>(), v["warp_error_ratio"].get<double>(),
                  v["label_vs_classical_median_px"].get<double>());
    std::printf("\n");
  });
}

ADF_COMMAND(70, setup);

}  // namespace
}  // namespace adf::cli
