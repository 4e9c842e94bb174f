#include "training_pass.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <span>

#include "adf/field/contraction.h"
#include "adf/field/distortion_loss.h"
#include "adf/field/point_depth_loss.h"
#include "adf/field/round_size.h"
#include "adf/field/volume_render.h"

namespace adf::field {
namespace {

template <typename T>
void grow(std::vector<T>& v, std::int64_t n) {
  if (static_cast<std::int64_t>(v.size()) < n) v.resize(static_cast<size_t>(n));
}

}  // namespace

void TrainingPass::run(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
                       const TrainingPassSettings& settings, GradientBuffer& grads) {
  int remaining = n_rays;
  while (remaining > 0) {
    remaining -= admit_rays(model, pixels, rng, remaining, settings);
    evaluate_rounds(model, settings);
    lay_out_by_ray();
    composite_and_grad(settings);
    backward(model.field, grads);
  }
}

int TrainingPass::admit_rays(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
                             const TrainingPassSettings& settings) {
  const double per_ray = std::max(1.0, 1.5 * static_cast<double>(settings.expected_samples_per_ray));
  const int n = std::clamp(static_cast<int>(static_cast<double>(kPassSamples) / per_ray), 1, n_rays);
  rays_.resize(static_cast<size_t>(n));
  targets_.resize(static_cast<size_t>(n));
  backgrounds_.resize(static_cast<size_t>(n));
  for (size_t r = 0; r < static_cast<size_t>(n); ++r) {
    Ray ray;
    Eigen::Vector3f target;
    float alpha = 1.0f;
    float t_point = 0.0f;
    if (settings.point_ray_share > 0.0f && rng.next_float() < settings.point_ray_share)
      pixels.sample_point(rng, ray, target, t_point);
    else
      pixels.sample(rng, ray, target, alpha);
    Eigen::Vector3f background = settings.background;
    if (settings.random_background) {
      background = Eigen::Vector3f(rng.next_float(), rng.next_float(), rng.next_float());
      target += (1.0f - alpha) * (background - settings.scene_background);  // re-composite
    }
    PassRay& pr = rays_[r];
    pr = PassRay{};
    pr.origin = ray.origin;
    pr.dir = ray.dir;
    pr.cursor = RayMarchCursor{model.march.t_near};
    pr.jitter = rng.next_float();
    pr.t_point = t_point;
    pr.room = settings.first_segment;
    targets_[r] = target;
    backgrounds_[r] = background;
  }
  return n;
}

std::int64_t TrainingPass::march_round(const Model& model, Round& round) {
  const RayMarchOptions& march = model.march;
  std::int64_t capacity = 0;
  for (const int r : live_) capacity += rays_[static_cast<size_t>(r)].room;
  grow(round.t_start, capacity), grow(round.t_end, capacity), grow(round.position_work, 3 * capacity);
  grow(round.ray, capacity), grow(round.pos, capacity), grow(round.dir, capacity);
  std::int64_t m = 0;
  for (const int r : live_) {
    PassRay& pr = rays_[static_cast<size_t>(r)];
    const SampleSpan span{round.t_start.data() + m, round.t_end.data() + m, round.position_work.data() + 3 * m,
                          pr.room};
    const int k = march_ray_segment(pr.origin, pr.dir, march.t_far, pr.jitter, &model.occupancy, march.spacing,
                                    pr.room, pr.cursor, span);
    for (std::int64_t j = m; j < m + k; ++j) {
      const float* p = round.position_work.data() + 3 * j;
      round.pos[static_cast<size_t>(j)] = grid_coord_from_work(Eigen::Vector3f(p[0], p[1], p[2]));
      round.dir[static_cast<size_t>(j)] = pr.dir;
      round.ray[static_cast<size_t>(j)] = r;
    }
    pr.first = static_cast<int>(m);
    pr.count = k;
    m += k;
  }
  return m;
}

void TrainingPass::evaluate_rounds(const Model& model, const TrainingPassSettings& settings) {
  const int max_per_ray = model.march.max_samples_per_ray;
  // Transmittance before sample i is exp(-optical depth); below the cut-off the ray is done.
  const float od_max = -std::log(settings.transmittance_min);
  live_.resize(rays_.size());
  std::iota(live_.begin(), live_.end(), 0);
  n_rounds_ = 0;
  while (!live_.empty()) {
    // The last few rays ask for at least a network block between them (a block costs the same
    // full or not).
    const int block_share = block_fill_share(live_.size(), kBlockSize);
    for (const int r : live_) {
      PassRay& pr = rays_[static_cast<size_t>(r)];
      pr.room = std::min(std::max(pr.room, block_share), max_per_ray - pr.evaluated);
    }
    if (static_cast<int>(rounds_.size()) <= n_rounds_) rounds_.emplace_back();
    Round& round = rounds_[static_cast<size_t>(n_rounds_++)];
    const std::int64_t m = march_round(model, round);
    round.n = m;
    evaluated_samples_ += m;
    grow(round.rgb, m), grow(round.sigma, m);
    const auto count = static_cast<size_t>(m);
    if (m > 0)
      model.field.forward(std::span(round.pos.data(), count), std::span(round.dir.data(), count),
                        std::span(round.sigma.data(), count), std::span(round.rgb.data(), count), round.workspace);
    // Advance each ray's optical depth over its new samples; retire the finished rays. Sample i
    // is used when the optical depth in front of it is within the cut-off.
    size_t still = 0;
    for (const int r : live_) {
      PassRay& pr = rays_[static_cast<size_t>(r)];
      const float od_before = pr.optical_depth;
      float od = od_before;
      float last_od = 0.0f;
      int in_front = 0;  // this round's samples within the cut-off
      for (; in_front < pr.count && !(od > od_max); ++in_front) {
        const auto j = static_cast<size_t>(pr.first + in_front);
        last_od = round.sigma[j] * (round.t_end[j] - round.t_start[j]);
        od += last_od;
      }
      const int evaluated_before = pr.evaluated;
      pr.evaluated += pr.count;
      pr.optical_depth = od;
      if (od > od_max || pr.cursor.done || pr.evaluated >= max_per_ray) {
        pr.used = evaluated_before + in_front;
        continue;
      }
      pr.room = next_round_samples_from_last(std::exp(-od_before), std::exp(-od), pr.count, last_od,
                                             settings.transmittance_min, settings.min_segment, settings.max_segment);
      live_[still++] = r;
    }
    live_.resize(still);
  }
}

void TrainingPass::lay_out_by_ray() {
  const size_t n_rays = rays_.size();
  ray_begin_.resize(n_rays + 1);
  ray_begin_[0] = 0;
  for (size_t r = 0; r < n_rays; ++r) ray_begin_[r + 1] = ray_begin_[r] + rays_[r].evaluated;
  const std::int64_t total = ray_begin_[n_rays];
  for (auto* v : {&t_start_, &t_end_, &sigma_, &weights_, &dl_dsigma_, &s_start_, &s_end_, &dl_dw_}) grow(*v, total);
  grow(rgb_, total), grow(dl_drgb_, total);
  fill_.assign(ray_begin_.begin(), ray_begin_.end() - 1);
  for (int k = 0; k < n_rounds_; ++k) {
    Round& round = rounds_[static_cast<size_t>(k)];
    grow(round.sample, round.n);
    for (std::int64_t j = 0; j < round.n; ++j) {
      const auto js = static_cast<size_t>(j);
      const auto i = static_cast<size_t>(fill_[static_cast<size_t>(round.ray[js])]++);
      round.sample[js] = static_cast<std::int64_t>(i);
      t_start_[i] = round.t_start[js];
      t_end_[i] = round.t_end[js];
      sigma_[i] = round.sigma[js];
      rgb_[i] = round.rgb[js];
    }
  }
}

void TrainingPass::composite_and_grad(const TrainingPassSettings& settings) {
  for (size_t r = 0; r < rays_.size(); ++r) {
    const std::int64_t b = ray_begin_[r];
    const int k = rays_[r].used;
    const float* rgb = rgb_[static_cast<size_t>(b)].data();
    const RayComposite<float> out = composite_ray<float>(k, sigma_.data() + b, rgb, t_start_.data() + b,
                                                         t_end_.data() + b, backgrounds_[r],
                                                         settings.transmittance_min, weights_.data() + b);
    const Eigen::Vector3f err = out.rgb - targets_[r];
    loss_sum_ += static_cast<double>(err.squaredNorm()) / 3.0;
    RayCompositeGrad<float> g;
    g.rgb = err * (2.0f / 3.0f * settings.inv_rays);
    const float* extra = nullptr;
    if (settings.distortion_weight > 0.0f && out.n_used > 0) {
      normalize_intervals(out.n_used, t_start_.data() + b, t_end_.data() + b, s_start_.data() + b, s_end_.data() + b);
      std::fill_n(dl_dw_.data() + b, k, 0.0f);
      distortion_loss_backward(out.n_used, weights_.data() + b, s_start_.data() + b, s_end_.data() + b,
                               settings.distortion_weight * settings.inv_rays, dl_dw_.data() + b);
      extra = dl_dw_.data() + b;
    }
    if (rays_[r].t_point > 0.0f && out.n_used > 0) {  // a point ray (only drawn with the loss on)
      if (extra == nullptr) std::fill_n(dl_dw_.data() + b, k, 0.0f);
      point_depth_loss_backward(out.n_used, t_start_.data() + b, t_end_.data() + b, rays_[r].t_point,
                                settings.point_depth_weight * settings.inv_rays, dl_dw_.data() + b);
      extra = dl_dw_.data() + b;
    }
    composite_ray_backward<float>(k, sigma_.data() + b, rgb, t_start_.data() + b, t_end_.data() + b,
                                  backgrounds_[r], weights_.data() + b, out, g, extra, dl_dsigma_.data() + b,
                                  dl_drgb_[static_cast<size_t>(b)].data());
    // Evaluated samples behind the cut-off take no part in the loss.
    for (std::int64_t i = b + k; i < ray_begin_[r + 1]; ++i) {
      dl_dsigma_[static_cast<size_t>(i)] = 0.0f;
      dl_drgb_[static_cast<size_t>(i)] = Eigen::Vector3f::Zero();
    }
    used_samples_ += k;
  }
}

void TrainingPass::backward(const RadianceField& field, GradientBuffer& grads) {
  for (int k = 0; k < n_rounds_; ++k) {
    Round& round = rounds_[static_cast<size_t>(k)];
    const auto m = static_cast<size_t>(round.n);
    if (m == 0) continue;
    grow(round.dl_dsigma, round.n), grow(round.dl_drgb, round.n);
    for (size_t j = 0; j < m; ++j) {
      const auto i = static_cast<size_t>(round.sample[j]);
      round.dl_dsigma[j] = dl_dsigma_[i];
      round.dl_drgb[j] = dl_drgb_[i];
    }
    field.backward(round.workspace, std::span<const float>(round.dl_dsigma.data(), m),
                   std::span<const Eigen::Vector3f>(round.dl_drgb.data(), m), grads);
  }
}

}  // namespace adf::field
