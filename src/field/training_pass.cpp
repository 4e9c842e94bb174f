#include "training_pass.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "adf/field/contraction.h"
#include "adf/field/distortion_loss.h"
#include "adf/field/ray_marcher.h"
#include "adf/field/volume_render.h"

namespace adf::field {
namespace {

template <typename T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

}  // namespace

TrainingPass::TrainingPass() {
  const size_t n = static_cast<size_t>(kMarchCapacity);
  for (auto* v : {&t_start_, &t_end_, &sigma_, &weights_, &dl_dsigma_, &s_start_, &s_end_, &dl_dw_}) v->resize(n);
  position_work_.resize(3 * n);
  for (auto* v : {&grid_pos_, &dirs_, &rgb_, &dl_drgb_}) v->resize(n);
}

void TrainingPass::run(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
                       const TrainingPassSettings& settings, GradientBuffer& grads) {
  int remaining = n_rays;
  while (remaining > 0) {
    remaining -= march_rays(model, pixels, rng, remaining, settings);
    evaluate_rounds(model.field, settings);
    composite_and_grad(settings);
    backward(model.field, grads);
  }
}

int TrainingPass::march_rays(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
                             const TrainingPassSettings& settings) {
  const RayMarchOptions& march = model.march;
  const std::int64_t max_per_ray = march.max_samples_per_ray;
  targets_.clear();
  backgrounds_.clear();
  ray_begin_.assign(1, 0);
  std::int64_t n = 0;
  int admitted = 0;
  while (admitted < n_rays && n + max_per_ray <= kMarchCapacity) {
    Ray ray;
    Eigen::Vector3f target;
    float alpha = 1.0f;
    pixels.sample(rng, ray, target, alpha);
    Eigen::Vector3f background = settings.background;
    if (settings.random_background) {
      background = Eigen::Vector3f(rng.next_float(), rng.next_float(), rng.next_float());
      target += (1.0f - alpha) * (background - settings.scene_background);  // re-composite
    }
    const SampleSpan span{t_start_.data() + n, t_end_.data() + n, position_work_.data() + 3 * n, kMarchCapacity - n};
    const int k = march_ray(ray.origin, ray.dir, march.t_near, march.t_far, rng.next_float(), &model.occupancy, march,
                            span);
    for (int i = 0; i < k; ++i) {
      const float* p = position_work_.data() + 3 * (n + i);
      grid_pos_[static_cast<size_t>(n + i)] = grid_coord_from_work(Eigen::Vector3f(p[0], p[1], p[2]));
      dirs_[static_cast<size_t>(n + i)] = ray.dir;
    }
    n += k;
    targets_.push_back(target);
    backgrounds_.push_back(background);
    ray_begin_.push_back(n);
    ++admitted;
  }
  return admitted;
}

void TrainingPass::evaluate_rounds(const RadianceField& field, const TrainingPassSettings& settings) {
  const size_t n_rays = targets_.size();
  used_.assign(n_rays, 0);
  evaluated_.assign(n_rays, 0);
  optical_depth_.assign(n_rays, 0.0f);
  live_.clear();
  for (size_t r = 0; r < n_rays; ++r)
    if (ray_begin_[r + 1] > ray_begin_[r]) live_.push_back(static_cast<int>(r));
  // Transmittance before sample i is exp(-optical depth); below the cut-off the ray is done.
  const float od_max = -std::log(settings.transmittance_min);
  n_rounds_ = 0;
  int segment = settings.first_segment;
  while (!live_.empty()) {
    if (static_cast<int>(rounds_.size()) <= n_rounds_) rounds_.emplace_back();
    Round& round = rounds_[static_cast<size_t>(n_rounds_++)];
    // Gather the next segment of every live ray.
    round.sample.clear();
    for (const int r : live_) {
      const size_t ri = static_cast<size_t>(r);
      const std::int64_t b = ray_begin_[ri] + evaluated_[ri];
      const std::int64_t e = std::min<std::int64_t>(ray_begin_[ri + 1], b + segment);
      for (std::int64_t i = b; i < e; ++i) round.sample.push_back(i);
    }
    const size_t m = round.sample.size();
    evaluated_samples_ += static_cast<std::int64_t>(m);
    grow(round.pos, m), grow(round.dir, m), grow(round.rgb, m), grow(round.sigma, m);
    for (size_t j = 0; j < m; ++j) {
      const size_t i = static_cast<size_t>(round.sample[j]);
      round.pos[j] = grid_pos_[i];
      round.dir[j] = dirs_[i];
    }
    field.forward(std::span(round.pos.data(), m), std::span(round.dir.data(), m), std::span(round.sigma.data(), m),
                  std::span(round.rgb.data(), m), round.workspace);
    for (size_t j = 0; j < m; ++j) {
      const size_t i = static_cast<size_t>(round.sample[j]);
      sigma_[i] = round.sigma[j];
      rgb_[i] = round.rgb[j];
    }
    // Advance each ray's optical depth over its new samples; retire the finished rays.
    size_t still = 0;
    for (const int r : live_) {
      const size_t ri = static_cast<size_t>(r);
      const std::int64_t begin = ray_begin_[ri], end = ray_begin_[ri + 1];
      const std::int64_t b = begin + evaluated_[ri];
      const std::int64_t e = std::min<std::int64_t>(end, b + segment);
      float od = optical_depth_[ri];
      bool done = false;
      for (std::int64_t i = b; i < e; ++i) {
        if (od > od_max) {
          used_[ri] = static_cast<int>(i - begin);
          done = true;
          break;
        }
        od += sigma_[static_cast<size_t>(i)] * (t_end_[static_cast<size_t>(i)] - t_start_[static_cast<size_t>(i)]);
      }
      optical_depth_[ri] = od;
      evaluated_[ri] = static_cast<int>(e - begin);
      if (!done && e == end) {
        used_[ri] = static_cast<int>(end - begin);
        done = true;
      }
      if (!done) live_[still++] = r;
    }
    live_.resize(still);
    segment = settings.next_segment;
  }
}

void TrainingPass::composite_and_grad(const TrainingPassSettings& settings) {
  for (size_t r = 0; r < targets_.size(); ++r) {
    const std::int64_t b = ray_begin_[r];
    const int k = used_[r];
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
    composite_ray_backward<float>(k, sigma_.data() + b, rgb, t_start_.data() + b, t_end_.data() + b,
                                  backgrounds_[r], weights_.data() + b, out, g, extra, dl_dsigma_.data() + b,
                                  dl_drgb_[static_cast<size_t>(b)].data());
    // Evaluated samples behind the cut-off take no part in the loss.
    for (std::int64_t i = b + k; i < b + evaluated_[r]; ++i) {
      dl_dsigma_[static_cast<size_t>(i)] = 0.0f;
      dl_drgb_[static_cast<size_t>(i)] = Eigen::Vector3f::Zero();
    }
    used_samples_ += k;
  }
}

void TrainingPass::backward(const RadianceField& field, GradientBuffer& grads) {
  for (int k = 0; k < n_rounds_; ++k) {
    Round& round = rounds_[static_cast<size_t>(k)];
    const size_t m = round.sample.size();
    grow(round.dl_dsigma, m), grow(round.dl_drgb, m);
    for (size_t j = 0; j < m; ++j) {
      const size_t i = static_cast<size_t>(round.sample[j]);
      round.dl_dsigma[j] = dl_dsigma_[i];
      round.dl_drgb[j] = dl_drgb_[i];
    }
    field.backward(round.workspace, std::span<const float>(round.dl_dsigma.data(), m),
                   std::span<const Eigen::Vector3f>(round.dl_drgb.data(), m), grads);
  }
}

}  // namespace adf::field
