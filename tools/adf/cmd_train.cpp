// adf train SCENE --out MODEL: fit the radiance field on the CPU.
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/field/field_renderer.h"
#include "adf/field/trainer.h"
#include "command.h"
#include "progress.h"

namespace adf::cli {
namespace {

struct TrainArgs {
  std::string scene;
  std::string out;
  int downscale = 1;
  bool skip_missing = false;
  field::TrainOptions train;
  field::FieldConfig field;
};

double holdout_psnr(const field::Model& model, const Scene& scene, const std::vector<int>& views) {
  double sum = 0.0;
  for (int v : views) {
    const field::RenderedView r = field::render_view(model, scene.camera_of(v), scene.views[v].cam_from_world);
    sum += field::psnr(r.rgb, scene.images[v]);
  }
  return views.empty() ? 0.0 : sum / static_cast<double>(views.size());
}

void run_train(TrainArgs& args) {
  args.train.check();
  std::unique_ptr<tbb::global_control> threads;
  if (args.train.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, args.train.threads);
  std::fprintf(stderr, "adf train: loading %s\n", args.scene.c_str());
  SceneLoadOptions load;
  load.downscale = args.downscale;
  if (args.skip_missing) load.missing_images = MissingImages::Skip;
  const Scene scene = load_scene(args.scene, load);
  std::fprintf(stderr, "adf train: %zu views at %dx%d\n", scene.views.size(), scene.cameras[0].width,
               scene.cameras[0].height);

  field::Trainer trainer(scene, args.field, args.train);
  ProgressLine line;
  const field::TrainResult result = trainer.train([&](const field::TrainProgress& p) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "step %lld%s  loss %.5f  psnr %.2f dB  %.2f M samples/s  %.0f rays x %.0f samples  occupied %.1f%%  ETA %s",
                  static_cast<long long>(p.step),
                  p.total_steps > 0 ? ("/" + std::to_string(p.total_steps)).c_str() : "", p.loss, p.psnr,
                  p.samples_per_second / 1e6, p.rays_per_step, p.samples_per_ray, 100.0 * p.occupied_fraction,
                  format_duration(p.eta_seconds).c_str());
    line.update(buf);
  });
  line.finish();

  const field::Model& model = trainer.model();
  save_model(args.out, model);
  nlohmann::json metrics = {{"steps", result.steps},
                            {"train_seconds", result.train_seconds},
                            {"samples_per_second", result.samples_per_second},
                            {"total_samples", result.total_samples},
                            {"train_loss", result.final_loss},
                            {"train_psnr", result.final_psnr},
                            {"views_train", trainer.training_views().size()},
                            {"views_holdout", trainer.holdout_views().size()},
                            {"downscale", args.downscale},
                            {"seed", args.train.seed},
                            {"threads", args.train.threads},
                            {"scene", args.scene}};
  if (!trainer.holdout_views().empty()) {
    std::fprintf(stderr, "adf train: rendering %zu held-out views\n", trainer.holdout_views().size());
    metrics["test_psnr"] = holdout_psnr(model, scene, trainer.holdout_views());
  }
  write_text_atomically(std::filesystem::path(args.out) / "metrics.json", metrics.dump(2) + "\n");
  std::printf("trained %lld steps in %.1f s (%.2f M samples/s), train PSNR %.2f dB", static_cast<long long>(result.steps),
              result.train_seconds, result.samples_per_second / 1e6, result.final_psnr);
  if (metrics.contains("test_psnr")) std::printf(", held-out PSNR %.2f dB", metrics["test_psnr"].get<double>());
  std::printf("\nmodel: %s\n", field::model_checkpoint_path(args.out).string().c_str());
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = parent.add_subcommand("train", "Train the radiance field of a scene on the CPU");
  cmd->add_option("SCENE", args->scene, "Scene: transforms.json (or its folder) or a COLMAP model")->required();
  cmd->add_option("--out", args->out, "Model folder to write (model.adf, metrics.json)")->required();
  auto* steps = cmd->add_option("--steps", args->train.steps, "Optimiser steps");
  auto* minutes = cmd->add_option("--minutes", args->train.minutes, "Wall-clock training budget (default 5)");
  steps->excludes(minutes);
  cmd->add_option("--downscale", args->downscale, "Integer image downscale")->check(CLI::PositiveNumber);
  cmd->add_option("--holdout", args->train.holdout, "Keep every K-th view out of training and report test_psnr");
  cmd->add_option("--seed", args->train.seed, "Random seed");
  cmd->add_flag("--skip-missing-images", args->skip_missing, "Drop views whose image file is missing");
  cmd->add_option("--threads", args->train.threads, "Worker threads (0: all cores)");
  cmd->add_option("--distortion", args->train.distortion_weight, "Distortion-loss weight (mip-NeRF 360), 0 = off");
  cmd->add_option("--batch-samples", args->train.target_samples_per_step, "Target samples per step");
  cmd->add_option("--levels", args->field.n_levels, "Hash-grid levels");
  cmd->add_option("--log2-table", args->field.log2_hashmap_size, "log2 of the hash-table size per level");
  cmd->add_option("--lr", args->train.adam.learning_rate, "Adam learning rate");
  cmd->callback([args, steps, minutes] {
    if (steps->count() == 0 && minutes->count() == 0) args->train.minutes = 5.0;
    run_train(*args);
  });
}

ADF_COMMAND(30, setup);

}  // namespace
}  // namespace adf::cli
