#include "train_job.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "adf/core/atomic_file.h"
#include "adf/core/scene.h"
#include "adf/field/field_renderer.h"
#include "adf/field/model.h"
#include "progress.h"

namespace adf::cli {

void run_train_job(const TrainJob& job) {
  job.train.check();
  SceneLoadOptions load;
  load.downscale = job.downscale;
  if (job.skip_missing) load.missing_images = MissingImages::Skip;
  const Scene scene = load_scene(job.scene, load);
  std::fprintf(stderr, "adf train: %zu views at %dx%d\n", scene.views.size(), scene.cameras[0].width,
               scene.cameras[0].height);
  field::Trainer trainer(scene, job.field, job.train);
  ProgressLine line;
  const field::TrainResult result = trainer.train([&](const field::TrainProgress& p) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "train: step %lld  psnr %.2f dB  %.2f M samples/s  ETA %s",
                  static_cast<long long>(p.step), p.psnr, p.samples_per_second / 1e6,
                  format_duration(p.eta_seconds).c_str());
    line.update(buf);
  });
  line.finish();
  save_model(job.out, trainer.model());
  const nlohmann::json metrics = {{"steps", result.steps},
                                  {"train_seconds", result.train_seconds},
                                  {"samples_per_second", result.samples_per_second},
                                  {"total_samples", result.total_samples},
                                  {"train_loss", result.final_loss},
                                  {"train_psnr", result.final_psnr},
                                  {"views_train", trainer.training_views().size()},
                                  {"views_holdout", trainer.holdout_views().size()},
                                  {"downscale", job.downscale},
                                  {"seed", job.train.seed},
                                  {"threads", job.train.threads},
                                  {"scene", job.scene}};
  write_text_atomically(std::filesystem::path(job.out) / "metrics.json", metrics.dump(2) + "\n");
  std::fprintf(stderr, "adf train: %lld steps in %.1f s, train PSNR %.2f dB\n", static_cast<long long>(result.steps),
               result.train_seconds, result.final_psnr);
}

}  // namespace adf::cli
