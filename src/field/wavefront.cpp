#include "adf/field/wavefront.h"

#include "adf/field/contraction.h"
#include "adf/field/fast_exp.h"
#include "adf/field/ray_quantiles.h"
#include "adf/field/volume_render.h"

namespace adf::field {

void WavefrontSlots::reserve(int slots, int max_samples) {
  max_per_ray = max_samples;
  const std::size_t n = static_cast<std::size_t>(slots) * static_cast<std::size_t>(max_samples);
  t_start.resize(n), t_end.resize(n), pos.resize(3 * n), sigma.resize(n), rgb.resize(3 * n), weights.resize(n);
  const auto k = static_cast<std::size_t>(slots);
  item.resize(k), count.resize(k), limit.resize(k), round.resize(k), last.resize(k), cursor.resize(k);
  shade.resize(k), transmittance_before.resize(k);
}

void SampleBatch::clear() { pos.clear(), dir.clear(), ray.clear(), slot.clear(); }

void SampleBatch::add(const float* position_work, const Eigen::Vector3f& direction, int ray_index, int slot_index) {
  pos.push_back(grid_coord_from_work(Eigen::Vector3f(position_work[0], position_work[1], position_work[2])));
  dir.push_back(direction);
  ray.push_back(ray_index);
  slot.push_back(slot_index);
}

void SampleBatch::evaluate(const RenderModel& model, const FieldRenderOptions& options, int slots_per_ray,
                           const float* t_start, const float* t_end, float* sigma_out, float* rgb_out,
                           RayShade* shade, bool color) {
  const size_t n = pos.size();
  if (n == 0) return;
  const auto geo = static_cast<size_t>(model.field().config().geo_feature_dims);
  sigma.resize(n);
  features.resize(color ? n * geo : 0);
  model.field().forward_density_features(pos, sigma, features);
  // Every sample's optical thickness, then its opacity and transmittance factor in one
  // vectorised pass (fast_exp.h), before the per-ray walk below.
  optical_depth.resize(n), opacity.resize(n), survive.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(ray[i]) * static_cast<size_t>(slots_per_ray) + static_cast<size_t>(slot[i]);
    optical_depth[i] = sigma[i] * (t_end[k] - t_start[k]);
  }
  for (size_t i = 0; i < n; ++i) {
    opacity[i] = one_minus_exp_neg(optical_depth[i]);
    survive[i] = exp_neg(optical_depth[i]);
  }
  if (!color) {
    for (size_t i = 0; i < n; ++i) {
      const size_t k = static_cast<size_t>(ray[i]) * static_cast<size_t>(slots_per_ray) + static_cast<size_t>(slot[i]);
      RayShade& sh = shade[ray[i]];
      sigma_out[k] = sigma[i];
      sh.transmittance *= survive[i];
      sh.last_optical_depth = optical_depth[i];
    }
    return;
  }
  color_sample.clear();
  for (size_t i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(ray[i]) * static_cast<size_t>(slots_per_ray) + static_cast<size_t>(slot[i]);
    RayShade& sh = shade[ray[i]];
    const float a = optical_depth[i];
    const float w = sh.transmittance * opacity[i];
    bool black = sh.transmittance < 0.5f * options.transmittance_min;
    if (!black && sh.black_weight + w <= options.color_weight_budget) {
      sh.black_weight += w;
      black = true;
    }
    sigma_out[k] = sigma[i];
    if (black) {
      for (int ch = 0; ch < 3; ++ch) rgb_out[3 * k + static_cast<size_t>(ch)] = 0.0f;
    } else {
      color_sample.push_back(static_cast<int>(i));
    }
    sh.transmittance *= survive[i];
    sh.last_optical_depth = a;
  }
  rgb.resize(color_sample.size());
  if (!color_sample.empty()) model.field().forward_color(features, dir, color_sample, rgb);  // read in place
  for (size_t j = 0; j < color_sample.size(); ++j) {
    const auto i = static_cast<size_t>(color_sample[j]);
    const size_t k = static_cast<size_t>(ray[i]) * static_cast<size_t>(slots_per_ray) + static_cast<size_t>(slot[i]);
    for (int ch = 0; ch < 3; ++ch) rgb_out[3 * k + static_cast<size_t>(ch)] = rgb[j][ch];
  }
}

namespace {

// composite_ray (volume_render.h, which training and the reference use) for finished render
// rays: the same sums, but every sample's opacity 1 - exp(-sigma dt) first, in one loop the
// compiler vectorises (fast_exp.h), and the transmittance carried as T_{i+1} = T_i - w_i
// (w_i = T_i alpha_i <= T_i, so it never goes negative). composite_ray's libm expf and expm1f
// per sample, used here, cost ~3% of a bake (perf, 640x480). Differs from composite_ray by float
// rounding only (tested). weights holds the opacities, then the weights.
RayComposite<float> composite_render_ray(int n, const float* sigma, const float* rgb, const float* t_start,
                                         const float* t_end, const Eigen::Vector3f& background,
                                         float transmittance_min, float* weights) {
  for (int i = 0; i < n; ++i) weights[i] = one_minus_exp_neg(sigma[i] * (t_end[i] - t_start[i]));
  RayComposite<float> out;
  float transmittance = 1.0f;
  int i = 0;
  for (; i < n && transmittance >= transmittance_min; ++i) {
    const float w = transmittance * weights[i];
    weights[i] = w;
    out.rgb += w * Eigen::Vector3f(rgb + 3 * i);
    out.depth_expected += w * 0.5f * (t_start[i] + t_end[i]);
    transmittance -= w;
  }
  out.n_used = i;
  for (; i < n; ++i) weights[i] = 0.0f;
  out.transmittance = transmittance;
  out.opacity = 1.0f - transmittance;
  out.rgb += transmittance * background;
  return out;
}

}  // namespace

RenderedRay finish_ray(int n, const float* sigma, const float* rgb, const float* t_start, const float* t_end,
                       const Eigen::Vector3f& background, float transmittance_min, float* weights) {
  const RayComposite<float> comp =
      composite_render_ray(n, sigma, rgb, t_start, t_end, background, transmittance_min, weights);
  RenderedRay o;
  o.rgb = comp.rgb;
  o.opacity = comp.opacity;
  o.t_expected = comp.opacity > 0.0f ? comp.depth_expected / comp.opacity : 0.0f;
  o.t_mid = weight_quantile<float>(n, weights, t_start, t_end, 0.5f);
  o.t_low = weight_quantile<float>(n, weights, t_start, t_end, 0.1f);
  o.t_high = weight_quantile<float>(n, weights, t_start, t_end, 0.9f);
  o.n_samples = n;
  return o;
}

}  // namespace adf::field
