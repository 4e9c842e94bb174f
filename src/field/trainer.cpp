#include "adf/field/trainer.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/contraction.h"
#include "adf/field/distortion_loss.h"
#include "adf/field/volume_render.h"

namespace adf::field {
namespace {

// Samples one chunk processes per forward/backward pass: bounds the workspace (about 1 KB per
// sample) while keeping the network kernels busy.
constexpr std::int64_t kPassSamples = 1 << 15;
// The compositor's early-termination threshold (volume_render.h), applied before the colour MLP.
constexpr float kTransmittanceMin = 1e-4f;

double psnr_of_mse(double mse) { return mse > 0.0 ? -10.0 * std::log10(mse) : 99.0; }

}  // namespace

void TrainOptions::check() const {
  if (steps < 0) throw_input_error("train options", "--steps", "expected a non-negative step count");
  if (steps == 0 && !(minutes > 0.0)) throw_input_error("train options", "--steps/--minutes", "expected --steps N or --minutes M");
  if (target_samples_per_step < 1024) throw_input_error("train options", "target_samples_per_step", "expected >= 1024");
  if (max_rays_per_step < 1) throw_input_error("train options", "max_rays_per_step", "expected >= 1");
  if (holdout < 0 || holdout == 1) throw_input_error("train options", "--holdout", "expected 0 (none) or K >= 2");
  if (threads < 0) throw_input_error("train options", "--threads", "expected >= 0");
  if (!(distortion_weight >= 0.0f)) throw_input_error("train options", "--distortion", "expected >= 0");
  if (occupancy_interval < 1) throw_input_error("train options", "occupancy_interval", "expected >= 1");
  if (occupancy_warmup_steps < 0) throw_input_error("train options", "occupancy_warmup_steps", "expected >= 0");
  adam.check();
}

// Per-worker state, allocated once and reused every step.
struct Trainer::Chunk {
  Pcg32 rng;
  std::vector<Ray> rays;
  std::vector<Eigen::Vector3f> targets;
  std::vector<std::int64_t> ray_begin;  // first sample of each ray in the pass, n_rays + 1
  std::vector<float> t_start, t_end, position_work;
  std::vector<Eigen::Vector3f> grid_pos, dirs, rgb, dl_drgb;
  std::vector<float> sigma, weights, dl_dsigma, s_start, s_end, dl_dw;
  Workspace workspace;
  double loss_sum = 0.0;
  std::int64_t samples = 0;

  void reserve(std::int64_t n) {
    auto grow = [n](auto& v, std::int64_t per) { v.resize(static_cast<size_t>(n * per)); };
    grow(t_start, 1), grow(t_end, 1), grow(position_work, 3), grow(grid_pos, 1), grow(dirs, 1), grow(rgb, 1);
    grow(dl_drgb, 1), grow(sigma, 1), grow(weights, 1), grow(dl_dsigma, 1), grow(s_start, 1), grow(s_end, 1);
    grow(dl_dw, 1);
  }
};

Trainer::Trainer(const Scene& scene, const FieldConfig& config, const TrainOptions& options)
    : scene_(scene), options_(options) {
  options_.check();
  if (scene.images.size() != scene.views.size())
    throw_input_error(scene.source.string(), "images", "training needs the scene's images loaded");
  for (int v = 0; v < static_cast<int>(scene.views.size()); ++v) {
    if (options_.holdout > 0 && v % options_.holdout == 0)
      holdout_views_.push_back(v);
    else
      train_views_.push_back(v);
  }
  if (train_views_.empty()) throw_input_error(scene.source.string(), "--holdout", "no views left for training");

  OccupancyGridOptions occ;
  occ.seed = options_.seed ^ 0x0cc0ULL;
  FieldConfig cfg = config;
  cfg.seed = config.seed ^ options_.seed;
  model_ = std::make_unique<Model>(cfg, occ);
  model_->march.t_near = options_.t_near;
  model_->march.spacing = occ.spacing;
  model_->work_from_world = scene.work_from_world;
  model_->cameras = scene.cameras;
  for (int v = 0; v < static_cast<int>(scene.views.size()); ++v) {
    ModelView mv;
    mv.name = scene.views[v].name;
    mv.camera_index = scene.views[v].camera_index;
    mv.cam_from_world = scene.views[v].cam_from_world;
    mv.holdout = options_.holdout > 0 && v % options_.holdout == 0;
    model_->views.push_back(mv);
  }
  model_->scene_source = scene.source.string();
  model_->downscale = scene.downscale;

  pixels_ = std::make_unique<TrainingPixels>(scene, train_views_);
  adam_ = std::make_unique<Adam>(model_->field.layout(), options_.adam);
  const int n_chunks = options_.threads > 0 ? options_.threads : tbb::this_task_arena::max_concurrency();
  buffers_.resize(static_cast<size_t>(n_chunks));
  for (auto& b : buffers_) b.allocate(model_->field.layout());
  gradients_.allocate(model_->field.layout());
  for (int c = 0; c < n_chunks; ++c) {
    chunks_.push_back(std::make_unique<Chunk>());
    chunks_.back()->reserve(kPassSamples);
  }
}

Trainer::~Trainer() = default;

void Trainer::update_occupancy() { model_->occupancy.update(model_->density_fn()); }

double Trainer::step() {
  const std::int64_t step_index = adam_->step_count();
  const int n_chunks = static_cast<int>(chunks_.size());
  const int total_rays = static_cast<int>(std::clamp<double>(
      static_cast<double>(options_.target_samples_per_step) / samples_per_ray_estimate_, 64.0,
      static_cast<double>(options_.max_rays_per_step)));
  const float inv_rays = 1.0f / static_cast<float>(total_rays);
  const RadianceField& field = model_->field;
  const OccupancyGrid& grid = model_->occupancy;
  const RayMarchOptions& march = model_->march;
  const int max_per_ray = march.max_samples_per_ray;
  const Eigen::Vector3f background = model_->background;

  parallel_for(0, n_chunks, 1, [&](std::int64_t c) {
    Chunk& ch = *chunks_[static_cast<size_t>(c)];
    ch.rng = Pcg32(options_.seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(step_index),
                   static_cast<std::uint64_t>(c));
    ch.loss_sum = 0.0;
    ch.samples = 0;
    const int rays_begin = total_rays * static_cast<int>(c) / n_chunks;
    const int rays_end = total_rays * static_cast<int>(c + 1) / n_chunks;
    int next_ray = rays_begin;
    while (next_ray < rays_end) {
      // March rays into the pass buffers until another full-length ray might not fit.
      ch.rays.clear();
      ch.targets.clear();
      ch.ray_begin.assign(1, 0);
      std::int64_t n = 0;
      while (next_ray < rays_end && n + max_per_ray <= static_cast<std::int64_t>(ch.t_start.size())) {
        Ray ray;
        Eigen::Vector3f target;
        pixels_->sample(ch.rng, ray, target);
        const SampleSpan span{ch.t_start.data() + n, ch.t_end.data() + n, ch.position_work.data() + 3 * n,
                              static_cast<std::int64_t>(ch.t_start.size()) - n};
        const int k = march_ray(ray.origin, ray.dir, march.t_near, march.t_far, ch.rng.next_float(), &grid, march, span);
        for (int i = 0; i < k; ++i) {
          const float* p = ch.position_work.data() + 3 * (n + i);
          ch.grid_pos[static_cast<size_t>(n + i)] = grid_coord_from_work(Eigen::Vector3f(p[0], p[1], p[2]));
          ch.dirs[static_cast<size_t>(n + i)] = ray.dir;
        }
        n += k;
        ch.rays.push_back(ray);
        ch.targets.push_back(target);
        ch.ray_begin.push_back(n);
        ++next_ray;
      }
      // Early termination before the expensive part: densities of every marched sample (the
      // cheap density-only forward), then each ray keeps its samples up to the first one whose
      // transmittance is below the compositor's cut-off; only those run colour + backward.
      field.forward_density(std::span<const Eigen::Vector3f>(ch.grid_pos.data(), static_cast<size_t>(n)),
                            std::span<float>(ch.sigma.data(), static_cast<size_t>(n)));
      std::int64_t m = 0;
      for (size_t r = 0; r < ch.rays.size(); ++r) {
        const std::int64_t b = ch.ray_begin[r], e = ch.ray_begin[r + 1];
        ch.ray_begin[r] = m;
        float optical_depth = 0.0f;
        for (std::int64_t i = b; i < e; ++i) {
          if (std::exp(-optical_depth) < kTransmittanceMin) break;
          optical_depth += ch.sigma[static_cast<size_t>(i)] * (ch.t_end[static_cast<size_t>(i)] - ch.t_start[static_cast<size_t>(i)]);
          const size_t from = static_cast<size_t>(i), to = static_cast<size_t>(m);
          ch.t_start[to] = ch.t_start[from], ch.t_end[to] = ch.t_end[from];
          ch.grid_pos[to] = ch.grid_pos[from], ch.dirs[to] = ch.dirs[from];
          ++m;
        }
      }
      ch.ray_begin[ch.rays.size()] = m;
      n = m;
      const size_t ns = static_cast<size_t>(n);
      field.forward(std::span(ch.grid_pos.data(), ns), std::span(ch.dirs.data(), ns), std::span(ch.sigma.data(), ns),
                    std::span(ch.rgb.data(), ns), ch.workspace);
      for (size_t r = 0; r < ch.rays.size(); ++r) {
        const std::int64_t b = ch.ray_begin[r];
        const int k = static_cast<int>(ch.ray_begin[r + 1] - b);
        const float* rgb = ch.rgb[static_cast<size_t>(b)].data();
        const RayComposite<float> out =
            composite_ray<float>(k, ch.sigma.data() + b, rgb, ch.t_start.data() + b, ch.t_end.data() + b, background,
                                 kTransmittanceMin, ch.weights.data() + b);
        const Eigen::Vector3f err = out.rgb - ch.targets[r];
        ch.loss_sum += static_cast<double>(err.squaredNorm()) / 3.0;
        RayCompositeGrad<float> g;
        g.rgb = err * (2.0f / 3.0f * inv_rays);
        const float* extra = nullptr;
        if (options_.distortion_weight > 0.0f && out.n_used > 0) {
          normalize_intervals(out.n_used, ch.t_start.data() + b, ch.t_end.data() + b, ch.s_start.data() + b,
                              ch.s_end.data() + b);
          std::fill_n(ch.dl_dw.data() + b, k, 0.0f);
          distortion_loss_backward(out.n_used, ch.weights.data() + b, ch.s_start.data() + b, ch.s_end.data() + b,
                                   options_.distortion_weight * inv_rays, ch.dl_dw.data() + b);
          extra = ch.dl_dw.data() + b;
        }
        composite_ray_backward<float>(k, ch.sigma.data() + b, rgb, ch.t_start.data() + b, ch.t_end.data() + b,
                                      background, ch.weights.data() + b, out, g, extra, ch.dl_dsigma.data() + b,
                                      ch.dl_drgb[static_cast<size_t>(b)].data());
      }
      field.backward(ch.workspace, std::span<const float>(ch.dl_dsigma.data(), ns),
                     std::span<const Eigen::Vector3f>(ch.dl_drgb.data(), ns), buffers_[static_cast<size_t>(c)]);
      ch.samples += n;
    }
  });

  reduce_gradients(buffers_, gradients_);
  adam_->step(model_->field.params(), gradients_);
  model_->steps = adam_->step_count();

  double loss = 0.0;
  std::int64_t samples = 0;
  for (const auto& ch : chunks_) {
    loss += ch->loss_sum;
    samples += ch->samples;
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
  double ema_loss = -1.0;
  for (;;) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (options_.steps > 0 ? result.steps >= options_.steps : elapsed >= budget) break;
    const double loss = step();
    ++result.steps;
    result.loss_curve.push_back(loss);
    ema_loss = ema_loss < 0.0 ? loss : 0.9 * ema_loss + 0.1 * loss;
    const auto now = Clock::now();
    const double t = std::chrono::duration<double>(now - start).count();
    const bool last = options_.steps > 0 ? result.steps >= options_.steps : t >= budget;
    if (progress && (std::chrono::duration<double>(now - last_report).count() >= 1.0 || last)) {
      last_report = now;
      TrainProgress p;
      p.step = result.steps;
      p.total_steps = options_.steps;
      p.loss = ema_loss;
      p.psnr = psnr_of_mse(ema_loss);
      p.samples_per_second = static_cast<double>(total_samples_ - samples_at_start) / std::max(t, 1e-9);
      p.elapsed_seconds = t;
      p.eta_seconds = options_.steps > 0 ? t / result.steps * (options_.steps - result.steps) : std::max(0.0, budget - t);
      p.rays_per_step = step_rays_;
      p.samples_per_ray = static_cast<double>(step_samples_) / std::max(1, step_rays_);
      p.occupied_fraction = static_cast<double>(model_->occupancy.occupied_count()) /
                            static_cast<double>(model_->occupancy.n_cells());
      progress(p);
    }
  }
  result.train_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  result.total_samples = total_samples_ - samples_at_start;
  result.samples_per_second = static_cast<double>(result.total_samples) / std::max(result.train_seconds, 1e-9);
  result.final_loss = ema_loss;
  result.final_psnr = psnr_of_mse(ema_loss);
  return result;
}

}  // namespace adf::field
