#include "adf/app/train_job.h"

#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "adf/app/progress_line.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/scene.h"
#include "adf/core/stop_request.h"
#include "adf/field/field_renderer.h"
#include "adf/field/model.h"
#include "adf/field/render_model.h"
#include "adf/field/trainer.h"

namespace adf::app {
namespace {

std::string format_db(double db) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f dB", db);
  return buf;
}

// Mean PSNR of the model as trained (RenderModel::borrow: no snapshots, the trained grid).
double holdout_psnr(const field::Model& trained, const Scene& scene, const std::vector<int>& views) {
  const field::RenderModel model = field::RenderModel::borrow(trained);
  double sum = 0.0;
  for (int v : views) {
    // A stop request between views: rendering an early field's views takes minutes.
    throw_if_stop_requested("adf train", "the model is saved, its metrics.json is not; the same command trains again");
    const field::RenderedView r = field::render_view(model, scene.camera_of(v), scene.views[v].cam_from_world);
    sum += field::psnr(r.rgb, scene.images[v]);
  }
  return views.empty() ? 0.0 : sum / static_cast<double>(views.size());
}

// A copy of the model in training at `p`, as a model folder of its own (TrainJob::snapshot_minutes).
void save_snapshot(const TrainJob& job, double minutes, const field::Model& model, const field::TrainProgress& p) {
  const std::filesystem::path dir = snapshot_dir(job.out, minutes);
  save_model(dir, model);
  const nlohmann::json metrics = {{"snapshot_minutes", minutes},
                                  {"steps", p.step},
                                  {"train_seconds", p.elapsed_seconds},
                                  {"samples_per_second", p.samples_per_second},
                                  {"train_psnr", p.psnr},
                                  {"downscale", model.downscale},
                                  {"seed", job.train.seed},
                                  {"scene", job.scene}};
  write_text_atomically(dir / "metrics.json", metrics.dump(2) + "\n");
}

}  // namespace

void TrainJob::check() const {
  train.check();
  if (downscale < 0) throw_input_error("adf train", "--downscale", "expected an integer >= 1, or auto");
  for (size_t k = 0; k < snapshot_minutes.size(); ++k) {
    const double m = snapshot_minutes[k];
    if (!(m > 0.0 && std::isfinite(m)) || (k > 0 && !(m > snapshot_minutes[k - 1])))
      throw_input_error("adf train", "--snapshot-minutes", "expected ascending minutes > 0 (e.g. 1,2,4,8)");
  }
}

std::filesystem::path snapshot_dir(const std::filesystem::path& out, double minutes) {
  char name[32];
  std::snprintf(name, sizeof name, "%gmin", minutes);
  return out / "snapshots" / name;
}

TrainJob default_training() {
  TrainJob job;
  job.downscale = 0;
  job.train.minutes = 5.0;
  return job;
}

TrainJob default_run_training() {
  TrainJob job;
  job.downscale = 0;
  job.train.minutes = 8.0;
  job.train.holdout_pairs = 16;
  return job;
}

void run_train_job(const TrainJob& job) {
  job.check();
  std::unique_ptr<tbb::global_control> threads;
  if (job.train.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, job.train.threads);
  std::fprintf(stderr, "adf train: loading %s\n", job.scene.c_str());
  SceneLoadOptions load;
  if (job.skip_missing) load.missing_images = MissingImages::Skip;
  load.downscale = job.downscale;
  load.max_view_pixels = kAutoDownscalePixels;
  const Scene scene = load_scene(job.scene, load);
  std::string downscale_note;
  if (job.downscale == 0) {
    const std::string budget = std::to_string(kAutoDownscalePixels) + " pixels a view";
    downscale_note = scene.downscale == 1 ? " (full size: at most " + budget + ")"
                                          : " (downscale " + std::to_string(scene.downscale) + ", auto: at most " +
                                                budget + "; --downscale 1 trains at full size)";
  }
  std::fprintf(stderr, "adf train: %zu views at %dx%d%s\n", scene.views.size(), scene.cameras[0].width,
               scene.cameras[0].height, downscale_note.c_str());

  field::Trainer trainer(scene, job.field, job.train);
  if (job.train.holdout_pairs > 0) {
    const std::vector<field::HoldoutPair>& pairs = trainer.model().holdout_pairs;
    if (pairs.empty())
      std::fprintf(stderr, "adf train: warning: --holdout-pairs %d holds out no pair of %zu views (needs at least %d)\n",
                   job.train.holdout_pairs, scene.views.size(), job.train.holdout_pairs / 2 + 1);
    else
      std::fprintf(stderr, "adf train: %zu held-out pairs for adf validate (--holdout-pairs %d)\n", pairs.size(),
                   job.train.holdout_pairs);
  }
  ProgressLine line;
  size_t next_snapshot = 0;
  const field::TrainResult result = trainer.train([&](const field::TrainProgress& p) {
    // Progress comes between steps, at least once a second: a snapshot is at most a second late.
    for (; next_snapshot < job.snapshot_minutes.size() && p.elapsed_seconds >= 60.0 * job.snapshot_minutes[next_snapshot];
         ++next_snapshot)
      save_snapshot(job, job.snapshot_minutes[next_snapshot], trainer.model(), p);
    std::string total;  // built by append: GCC 12 warns (-Wrestrict) on "literal" + std::string
    if (p.total_steps > 0) total.append("/").append(std::to_string(p.total_steps));
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "train: step %lld%s  loss %.5f  psnr %.2f dB  %.2f M samples/s  %.0f rays x %.0f samples  "
                  "occupied %.1f%%  ETA %s",
                  static_cast<long long>(p.step), total.c_str(), p.loss, p.psnr,
                  p.samples_per_second / 1e6, p.rays_per_step, p.samples_per_ray, 100.0 * p.occupied_fraction,
                  format_duration(p.eta_seconds).c_str());
    std::string text = buf;
    if (p.reading.train_psnr > 0.0) {
      text += "  stop rule: ";
      if (!std::isnan(p.reading.held_out_psnr)) text += "held-out " + format_db(p.reading.held_out_psnr) + ", ";
      std::snprintf(buf, sizeof buf, "train %.2f dB, %+.2f dB over the window", p.reading.train_psnr,
                    std::isnan(p.yardstick_gain_db) ? 0.0 : p.yardstick_gain_db);
      text += buf;
    }
    line.update(text);
  });
  line.finish();
  throw_if_stop_requested("adf train", "the model was not saved; the same command trains again");

  const field::Model& model = trainer.model();
  save_model(job.out, model);
  nlohmann::json metrics = {{"steps", result.steps},
                            {"train_seconds", result.train_seconds},
                            {"samples_per_second", result.samples_per_second},
                            {"total_samples", result.total_samples},
                            {"evaluated_samples", result.evaluated_samples},
                            {"train_loss", result.final_loss},
                            {"train_psnr", result.final_psnr},
                            {"views_train", trainer.training_views().size()},
                            {"views_holdout", trainer.holdout_views().size()},
                            {"holdout_pairs", model.holdout_pairs.size()},
                            {"downscale", scene.downscale},
                            {"seed", job.train.seed},
                            {"threads", job.train.threads},
                            {"scene", job.scene},
                            {"stop_reason", field::stop_reason_name(result.stop_reason)},
                            {"stop_yardstick", result.yardstick_held_out ? "held_out_and_train_psnr" : "train_psnr"},
                            {"stop_probe_seconds", result.probe_seconds},
                            {"training_mlp", result.bf16_mlp ? "bf16" : "fp32"},
                            {"point_depth_weight", job.train.point_depth_weight},
                            {"point_observations", trainer.point_observations()}};
  nlohmann::json readings = nlohmann::json::array();
  for (const field::StopReading& r : result.readings)
    readings.push_back({{"minutes", r.minutes},
                        {"step", r.step},
                        {"train_psnr", r.train_psnr},
                        {"held_out_psnr", std::isnan(r.held_out_psnr) ? nlohmann::json() : nlohmann::json(r.held_out_psnr)}});
  metrics["stop_readings"] = readings;
  if (!trainer.holdout_views().empty()) {
    std::fprintf(stderr, "adf train: rendering %zu held-out views\n", trainer.holdout_views().size());
    metrics["test_psnr"] = holdout_psnr(model, scene, trainer.holdout_views());
  }
  write_text_atomically(std::filesystem::path(job.out) / "metrics.json", metrics.dump(2) + "\n");
  const double used_share = result.evaluated_samples > 0 ? static_cast<double>(result.total_samples) /
                                                              static_cast<double>(result.evaluated_samples)
                                                        : 1.0;
  std::fprintf(stderr, "adf train: %lld steps in %.1f s (%.2f M samples/s, %.0f%% of evaluated samples used), train PSNR %.2f dB",
               static_cast<long long>(result.steps), result.train_seconds, result.samples_per_second / 1e6,
               100.0 * used_share, result.final_psnr);
  if (metrics.contains("test_psnr")) std::fprintf(stderr, ", held-out PSNR %.2f dB", metrics["test_psnr"].get<double>());
  if (result.stop_reason == field::StopReason::Plateau)
    std::fprintf(stderr,
                 "\nadf train: stopped at a plateau after %.1f of %.1f min (%s %.2f dB over the latest third of "
                 "the time; --no-stop-rule trains the whole budget)",
                 result.train_seconds / 60.0, job.train.minutes,
                 result.yardstick_held_out ? "neither the held-out nor the training PSNR gained"
                                           : "the training PSNR gained less than",
                 job.train.stop.min_gain_db);
  std::fprintf(stderr, "\nadf train: model %s\n", field::model_checkpoint_path(job.out).string().c_str());
}

}  // namespace adf::app
