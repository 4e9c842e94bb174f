#include "adf/app/run_job.h"

#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "adf/app/bake_job.h"
#include "adf/app/extract_job.h"
#include "adf/app/train_job.h"
#include "adf/app/validate_job.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/folder_lock.h"
#include "adf/core/stop_request.h"
#include "adf/field/model.h"
#include "adf/geometry/model_mesh.h"
#include "adf/validate/validation_io.h"

namespace adf::app {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// The scene to train on: SCENE when it has poses, else OUT/scene posed from its photos.
std::string posed_scene(const RunJob& job, nlohmann::json& record, double& seconds) {
  const fs::path scene(job.scene);
  std::error_code ec;
  if (!fs::exists(scene, ec)) throw_input_error(job.scene, "SCENE", "no such file or folder");
  if (has_poses(scene)) return job.scene;
  const std::optional<fs::path> photos = photo_folder(scene);
  if (!photos)
    throw_input_error(job.scene, "SCENE",
                      "expected transforms.json, a COLMAP model (sparse/0) or a folder of photos, found none");
  PoseJob pose = job.pose;
  pose.photos = *photos;
  pose.out = job.out / "scene";
  if (pose_complete(pose.out)) {
    std::fprintf(stderr, "adf run: [0/4] pose: %s exists, skipped\n", (pose.out / "sparse" / "0").c_str());
  } else {
    std::fprintf(stderr, "adf run: [0/4] pose the photos of %s with COLMAP\n", photos->c_str());
    const auto start = Clock::now();
    run_pose_job(pose);
    seconds = seconds_since(start);
  }
  const fs::path pose_json = pose.out / "pose.json";
  if (fs::exists(pose_json)) {
    const nlohmann::json p = nlohmann::json::parse(read_text_file(pose_json));
    record["posed"] = {{"photos", p.value("photos", 0)}, {"registered", p.value("registered", 0)}};
  }
  return pose.out.string();
}

// The overall figures DONE records of a validation (validation_io.h's names).
nlohmann::json validation_summary(const validate::ValidationReport& r) {
  const auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  const validate::ValidationMetrics& m = r.overall;
  return {{"pairs", r.pairs.size()},
          {"warp_error", number(m.warp_error)},
          {"warp_error_classical", number(m.warp_error_classical)},
          {"warp_error_zero_flow", number(m.warp_error_zero_flow)},
          {"warp_error_ratio", number(m.warp_error_ratio)},
          {"ssim_error", number(m.ssim_error)},
          {"ssim_error_classical", number(m.ssim_error_classical)},
          {"label_vs_classical_median_px", number(m.label_vs_classical_median_px)},
          {"motion_median_px", number(m.motion_median_px)},
          {"psnr", number(m.psnr)},
          {"valid_fraction", number(m.valid_fraction)}};
}

// Stage 3: OUT/validation (skipped when complete, or when the model holds no held-out pairs).
nlohmann::json validation_stage(const RunJob& job, const fs::path& model_dir, double& seconds) {
  if (!job.validate) {
    std::fprintf(stderr, "adf run: [3/4] validate: off (--no-validate)\n");
    return nullptr;
  }
  const fs::path out = job.out / "validation";
  const fs::path json_file = validate::validation_json_path(out);
  if (fs::exists(json_file)) {
    std::fprintf(stderr, "adf run: [3/4] validate: %s exists, skipped\n", json_file.c_str());
    return validation_summary(validate::read_validation(json_file));
  }
  if (const field::Model model = field::load_model(model_dir); model.holdout_pairs.empty()) {
    std::fprintf(stderr,
                 "adf run: [3/4] validate: skipped, %s holds no held-out pairs (%zu views; --holdout-pairs K "
                 "needs at least K/2 + 1, and a model trained without it has none)\n",
                 model_dir.c_str(), model.views.size());
    return nullptr;
  }
  std::fprintf(stderr, "adf run: [3/4] validate the labels on held-out photos -> %s\n", out.c_str());
  const auto t = Clock::now();
  validate::ValidationOptions o;
  o.bake.thresholds = job.bake.bake.thresholds;
  o.bake.ao_margin_frac = job.bake.bake.ao_margin_frac;
  o.renderer = job.bake.renderer;
  o.hybrid = job.bake.hybrid;
  o.occupancy_refine = job.bake.occupancy_refine;
  o.fp32_mlp = job.bake.fp32_mlp;
  const validate::ValidationReport report = run_validate_job(model_dir, out, o);
  seconds = seconds_since(t);
  return validation_summary(report);
}

}  // namespace

void RunJob::check() const {
  if (out.empty()) throw_input_error("adf run", "--out", "expected an output folder");
  if (threads < 0) throw_input_error("adf run", "--threads", "expected >= 0 (0: all cores)");
  train.check();
  bake.check();
}

fs::path done_marker_path(const fs::path& out) { return out / "DONE"; }

nlohmann::json run_job(const RunJob& job) {
  job.check();
  const FolderLock lock(job.out, "adf run");  // one writer a run folder (core/folder_lock.h)
  std::unique_ptr<tbb::global_control> threads;
  if (job.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, job.threads);
  const auto start = Clock::now();
  nlohmann::json record = {{"scene", job.scene}, {"posed", nullptr}};
  double pose_seconds = 0.0, train_seconds = 0.0, extract_seconds = 0.0;

  TrainJob train = job.train;
  train.scene = posed_scene(job, record, pose_seconds);
  train.out = (job.out / "model").string();
  if (!job.validate) train.train.holdout_pairs = 0;
  train.train.threads = job.threads;
  train.train.seed = job.bake.seed;
  const fs::path metrics_path = fs::path(train.out) / "metrics.json";
  if (fs::exists(field::model_checkpoint_path(train.out)) && fs::exists(metrics_path)) {
    std::fprintf(stderr, "adf run: [1/4] train: %s exists, skipped\n", field::model_checkpoint_path(train.out).c_str());
  } else {
    if (train.train.steps > 0)
      std::fprintf(stderr, "adf run: [1/4] train %s (%lld steps)\n", train.scene.c_str(),
                   static_cast<long long>(train.train.steps));
    else
      std::fprintf(stderr, "adf run: [1/4] train %s (%.1f min)\n", train.scene.c_str(), train.train.minutes);
    const auto t = Clock::now();
    run_train_job(train);
    train_seconds = seconds_since(t);
  }
  const nlohmann::json metrics = nlohmann::json::parse(read_text_file(metrics_path));

  throw_if_stop_requested("adf run", "the completed stages are kept; the same command resumes");
  const fs::path mesh = fs::path(train.out) / "mesh.ply";
  if (fs::exists(mesh) && fs::exists(occupancy_grid_path(train.out))) {
    std::fprintf(stderr, "adf run: [2/4] extract: %s exists, skipped\n", mesh.c_str());
  } else {
    std::fprintf(stderr, "adf run: [2/4] extract the mesh -> %s\n", mesh.c_str());
    const auto t = Clock::now();
    ModelMeshOptions mesh_options;
    mesh_options.resolution = job.mesh_resolution;
    mesh_options.density_threshold = job.mesh_threshold;
    mesh_options.colors = job.mesh_colors;
    run_extract_job(train.out, mesh, mesh_options);
    extract_seconds = seconds_since(t);
  }

  throw_if_stop_requested("adf run", "the completed stages are kept; the same command resumes");
  double validate_seconds = 0.0;
  record["validation"] = validation_stage(job, train.out, validate_seconds);
  throw_if_stop_requested("adf run", "the completed stages are kept; the same command resumes");

  const fs::path dataset = job.out / "dataset";
  const int total_pairs = job.bake.pairs;
  std::fprintf(stderr, "adf run: [4/4] bake %d pairs into %s\n", total_pairs, dataset.c_str());
  const auto t = Clock::now();
  const bake::BakeSummary baked = run_bake_job(train.out, dataset.string(), job.bake);
  const double bake_seconds = seconds_since(t);
  const int pairs = baked.baked + baked.skipped;
  const double valid_fraction = baked.mean_valid_fraction;  // over every pair, resumed ones too

  record["seconds"] = seconds_since(start);
  record["stage_seconds"] = {
      {"pose", pose_seconds},         {"train", train_seconds}, {"extract", extract_seconds},
      {"validate", validate_seconds}, {"bake", bake_seconds}};
  record["steps"] = metrics.value("steps", 0);
  record["stop_reason"] = metrics.value("stop_reason", "");
  record["train_psnr"] = metrics.value("train_psnr", 0.0);
  record["test_psnr"] = metrics.contains("test_psnr") ? metrics["test_psnr"] : nlohmann::json(nullptr);
  record["pairs"] = pairs;
  record["valid_fraction"] = valid_fraction;
  record["dataset"] = dataset.string();
  write_text_atomically(done_marker_path(job.out), record.dump(2) + "\n");
  return record;
}

}  // namespace adf::app
