#include "adf/field/trainer.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/core/stop_request.h"
#include "training_pass.h"

namespace adf::field {
namespace {

// The compositor's early-termination threshold (volume_render.h).
constexpr float kTransmittanceMin = 1e-4f;

}  // namespace

void TrainOptions::check() const {
  if (steps < 0) throw_input_error("train options", "--steps", "expected a non-negative step count");
  if (steps == 0 && !(minutes > 0.0)) throw_input_error("train options", "--steps/--minutes", "expected --steps N or --minutes M");
  if (target_samples_per_step < 1024) throw_input_error("train options", "target_samples_per_step", "expected >= 1024");
  if (max_rays_per_step < 1) throw_input_error("train options", "max_rays_per_step", "expected >= 1");
  if (holdout < 0 || holdout == 1) throw_input_error("train options", "--holdout", "expected 0 (none) or K >= 2");
  if (holdout_pairs < 0 || (holdout_pairs > 0 && holdout_pairs < 4))
    throw_input_error("train options", "--holdout-pairs", "expected 0 (none) or K >= 4");
  if (threads < 0) throw_input_error("train options", "--threads", "expected >= 0");
  if (!(distortion_weight >= 0.0f)) throw_input_error("train options", "--distortion", "expected >= 0");
  if (!(point_depth_weight >= 0.0f)) throw_input_error("train options", "--point-depth", "expected >= 0");
  if (!(point_ray_share >= 0.0f && point_ray_share <= 1.0f))
    throw_input_error("train options", "point_ray_share", "expected a share in [0, 1]");
  if (occupancy_interval < 1) throw_input_error("train options", "occupancy_interval", "expected >= 1");
  if (occupancy_warmup_steps < 0) throw_input_error("train options", "occupancy_warmup_steps", "expected >= 0");
  adam.check();
  stop.check();
}

// Per-worker state, allocated once and reused every step.
struct Trainer::Chunk {
  Pcg32 rng;
  TrainingPass pass;
};

Trainer::Trainer(const Scene& scene, const FieldConfig& config, const TrainOptions& options)
    : scene_(scene), options_(options),
      bf16_mlp_(!options.fp32_mlp && RadianceField::training_network_supported()) {
  options_.check();
  if (scene.images.size() != scene.views.size())
    throw_input_error(scene.source.string(), "images", "training needs the scene's images loaded");
  HoldoutViews views;
  for (int v = 0; v < static_cast<int>(scene.views.size()); ++v) {
    views.names.push_back(scene.views[v].name);
    views.cam_from_world.push_back(scene.views[v].cam_from_world);
    views.focal_px.push_back(scene.camera_of(v).fx);
    views.size_px.emplace_back(scene.camera_of(v).width, scene.camera_of(v).height);
  }
  views.focus_world = scene.work_from_world.inverse() * Eigen::Vector3d::Zero();
  const HoldoutSelection holdout = select_holdout(views, options_.holdout, options_.holdout_pairs);
  for (int v = 0; v < static_cast<int>(scene.views.size()); ++v)
    (holdout.held_out[static_cast<size_t>(v)] ? holdout_views_ : train_views_).push_back(v);
  if (train_views_.empty())
    throw_input_error(scene.source.string(), "--holdout/--holdout-pairs", "no views left for training");

  OccupancyGridOptions occ;
  occ.seed = options_.seed ^ 0x0cc0ULL;
  FieldConfig cfg = config;
  cfg.seed = config.seed ^ options_.seed;
  model_ = std::make_unique<Model>(cfg, occ);
  model_->march.t_near = options_.t_near;
  model_->march.spacing = occ.spacing;
  model_->work_from_world = scene.work_from_world;
  model_->background = scene.background;
  model_->cameras = scene.cameras;
  for (int v = 0; v < static_cast<int>(scene.views.size()); ++v) {
    ModelView mv;
    mv.name = scene.views[v].name;
    mv.camera_index = scene.views[v].camera_index;
    mv.cam_from_world = scene.views[v].cam_from_world;
    mv.holdout = holdout.held_out[static_cast<size_t>(v)];
    model_->views.push_back(mv);
  }
  model_->holdout_pairs = holdout.pairs;
  // Absolute, so that a bake run from another folder still finds the photos (texture_source.h).
  model_->scene_source = scene.source.empty()
                             ? std::string()
                             : std::filesystem::absolute(scene.source).lexically_normal().string();
  model_->downscale = scene.downscale;

  pixels_ = std::make_unique<TrainingPixels>(scene, train_views_);
  // A timed run reads the yardsticks with the rule off too: metrics.json records the readings.
  if (!holdout_views_.empty() && options_.steps == 0)
    probe_ = std::make_unique<HeldOutProbe>(scene, holdout_views_, options_.stop.probe_rays, options_.seed);
  adam_ = std::make_unique<Adam>(model_->field.layout(), options_.adam);
  const int n_chunks = options_.threads > 0 ? options_.threads : tbb::this_task_arena::max_concurrency();
  buffers_.resize(static_cast<size_t>(n_chunks));
  for (auto& b : buffers_) b.allocate(model_->field.layout());
  gradients_.allocate(model_->field.layout());
  for (int c = 0; c < n_chunks; ++c) chunks_.push_back(std::make_unique<Chunk>());
}

Trainer::~Trainer() = default;

void Trainer::update_occupancy() { model_->occupancy.update(model_->density_fn()); }

double Trainer::step() {
  const std::int64_t step_index = adam_->step_count();
  const int n_chunks = static_cast<int>(chunks_.size());
  // The bf16 copy of the MLP weights the passes run (Adam's write through params() dropped the last one).
  if (bf16_mlp_ && !model_->field.has_training_network()) model_->field.freeze_training_network();
  const int total_rays = static_cast<int>(std::clamp<double>(
      static_cast<double>(options_.target_samples_per_step) / samples_per_ray_estimate_, 64.0,
      static_cast<double>(options_.max_rays_per_step)));
  TrainingPassSettings settings;
  // The first round is half the running estimate of used samples per ray (at least 8): rays
  // that stop early waste the rest of their first round, rays that go on cost one more round
  // (cheap). On the synth scene (1200 steps) this evaluated 9% samples past the cut-off where
  // 0.8 x (at least 16) evaluated 13%, for 1.026x the used samples/s.
  settings.first_segment = static_cast<int>(std::clamp(0.5 * samples_per_ray_estimate_, 8.0, 64.0));
  settings.max_segment = static_cast<int>(std::clamp(samples_per_ray_estimate_ / 8.0, 8.0, 64.0));
  settings.expected_samples_per_ray = static_cast<float>(samples_per_ray_estimate_);
  settings.transmittance_min = kTransmittanceMin;
  settings.distortion_weight = step_index >= options_.distortion_start_step ? options_.distortion_weight : 0.0f;
  settings.inv_rays = 1.0f / static_cast<float>(total_rays);
  if (options_.point_depth_weight > 0.0f && pixels_->num_point_observations() > 0) {
    settings.point_ray_share = options_.point_ray_share;
    settings.point_depth_weight = options_.point_depth_weight;
  }
  settings.random_background = options_.random_background && pixels_->has_alpha();
  settings.background = model_->background;
  settings.scene_background = scene_.background;

  parallel_for(0, n_chunks, 1, [&](std::int64_t c) {
    Chunk& ch = *chunks_[static_cast<size_t>(c)];
    ch.rng = Pcg32(options_.seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(step_index),
                   static_cast<std::uint64_t>(c));
    ch.pass.reset();
    const int rays_begin = total_rays * static_cast<int>(c) / n_chunks;
    const int rays_end = total_rays * static_cast<int>(c + 1) / n_chunks;
    ch.pass.run(*model_, *pixels_, ch.rng, rays_end - rays_begin, settings, buffers_[static_cast<size_t>(c)]);
  });

  reduce_gradients(buffers_, gradients_);
  adam_->step(model_->field.params(), gradients_);
  model_->steps = adam_->step_count();

  double loss = 0.0;
  std::int64_t samples = 0;
  for (const auto& ch : chunks_) {
    loss += ch->pass.loss_sum();
    samples += ch->pass.used_samples();
    total_evaluated_ += ch->pass.evaluated_samples();
  }
  step_samples_ = samples;
  step_rays_ = total_rays;
  total_samples_ += samples;
  // Running estimate of samples per ray for sizing the next batch (as instant-ngp does).
  const double spr = std::max(1.0, static_cast<double>(samples) / total_rays);
  samples_per_ray_estimate_ = 0.7 * samples_per_ray_estimate_ + 0.3 * spr;
  if (adam_->step_count() >= options_.occupancy_warmup_steps && adam_->step_count() % options_.occupancy_interval == 0)
    update_occupancy();
  return loss / total_rays;
}

TrainResult Trainer::train(const std::function<void(const TrainProgress&)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto last_report = start;
  TrainResult result;
  const double budget = options_.minutes * 60.0;
  std::int64_t samples_at_start = total_samples_;
  const std::int64_t evaluated_at_start = total_evaluated_;
  double ema_loss = -1.0;
  // The stop rule's yardsticks (stop_rule.h), read every check_minutes of a timed run.
  const bool timed = options_.steps == 0;
  PlateauRule plateau(options_.stop);
  result.yardstick_held_out = probe_ != nullptr;
  double next_check = options_.stop.check_minutes * 60.0;
  double loss_since_check = 0.0;
  std::int64_t steps_since_check = 0;
  result.stop_reason = timed ? StopReason::Budget : StopReason::Steps;
  for (;;) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (timed ? elapsed >= budget : result.steps >= options_.steps) break;
    if (stop_requested()) break;  // SIGTERM / SIGINT (core/stop_request.h): the caller throws Interrupted
    if (timed && elapsed >= next_check && steps_since_check > 0) {
      next_check = elapsed + options_.stop.check_minutes * 60.0;
      StopReading reading{elapsed / 60.0, result.steps, psnr_of_mse(loss_since_check / steps_since_check)};
      if (probe_) {
        const auto probe_start = Clock::now();
        reading.held_out_psnr = probe_->psnr(*model_);
        result.probe_seconds += std::chrono::duration<double>(Clock::now() - probe_start).count();
      }
      loss_since_check = 0.0, steps_since_check = 0;
      if (plateau.add(reading)) {
        result.stop_reason = StopReason::Plateau;
        break;
      }
    }
    const double loss = step();
    ++result.steps;
    result.loss_curve.push_back(loss);
    loss_since_check += loss, ++steps_since_check;
    ema_loss = ema_loss < 0.0 ? loss : 0.9 * ema_loss + 0.1 * loss;
    const auto now = Clock::now();
    const double t = std::chrono::duration<double>(now - start).count();
    const bool last = timed ? t >= budget : result.steps >= options_.steps;
    if (progress && (std::chrono::duration<double>(now - last_report).count() >= 1.0 || last)) {
      last_report = now;
      TrainProgress p;
      p.step = result.steps;
      p.total_steps = options_.steps;
      p.loss = ema_loss;
      p.psnr = psnr_of_mse(ema_loss);
      p.samples_per_second = static_cast<double>(total_samples_ - samples_at_start) / std::max(t, 1e-9);
      p.elapsed_seconds = t;
      p.eta_seconds = timed ? std::max(0.0, budget - t) : t / result.steps * (options_.steps - result.steps);
      p.rays_per_step = step_rays_;
      p.samples_per_ray = static_cast<double>(step_samples_) / std::max(1, step_rays_);
      p.occupied_fraction = static_cast<double>(model_->occupancy.occupied_count()) /
                            static_cast<double>(model_->occupancy.n_cells());
      if (!plateau.readings().empty()) {
        p.reading = plateau.readings().back();
        p.yardstick_gain_db = plateau.last_gain_db();
      }
      progress(p);
    }
  }
  result.readings = plateau.readings();
  result.train_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  result.total_samples = total_samples_ - samples_at_start;
  result.evaluated_samples = total_evaluated_ - evaluated_at_start;
  result.samples_per_second = static_cast<double>(result.total_samples) / std::max(result.train_seconds, 1e-9);
  result.bf16_mlp = bf16_mlp_;
  result.final_loss = ema_loss;
  result.final_psnr = psnr_of_mse(ema_loss);
  return result;
}

}  // namespace adf::field
