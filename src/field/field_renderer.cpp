#include "adf/field/field_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/contraction.h"
#include "adf/field/fast_exp.h"
#include "adf/field/ray_quantiles.h"
#include "adf/field/ray_tiles.h"
#include "adf/field/round_size.h"
#include "adf/field/volume_render.h"

namespace adf::field {
namespace {

// Smallest later round of a ray (round_size.h): a few samples, so that a round still batches
// thousands of samples per tile.
constexpr int kMinRoundSamples = 4;

// Per-thread storage of one tile: every ray owns max_samples_per_ray slots.
struct TileScratch {
  int max_per_ray = 0;
  std::vector<float> t_start, t_end, pos, sigma, rgb, weights;
  std::vector<int> count, round, last;  // samples so far, next round's, last round's
  std::vector<RayMarchCursor> cursor;
  std::vector<RayShade> shade;
  std::vector<float> transmittance_before;
  std::vector<int> live;
  SampleBatch batch;

  void reserve(int tile, int max_samples) {
    max_per_ray = max_samples;
    const size_t n = static_cast<size_t>(tile) * static_cast<size_t>(max_samples);
    t_start.resize(n), t_end.resize(n), pos.resize(3 * n), sigma.resize(n), rgb.resize(3 * n), weights.resize(n);
    const size_t t = static_cast<size_t>(tile);
    count.resize(t), round.resize(t), last.resize(t);
    cursor.resize(t);
    shade.resize(t), transmittance_before.resize(t);
  }
};

void render_tile(const Model& model, const Ray* rays, int n, RenderedRay* out, const FieldRenderOptions& opt,
                 TileScratch& s) {
  const RayMarchOptions& march = model.march;
  const int cap = s.max_per_ray;
  s.live.clear();
  for (int r = 0; r < n; ++r) {
    s.count[static_cast<size_t>(r)] = 0;
    s.cursor[static_cast<size_t>(r)] = RayMarchCursor{march.t_near, false, false, model.march_step_table.get()};
    s.shade[static_cast<size_t>(r)] = RayShade{};
    s.round[static_cast<size_t>(r)] = opt.segment_samples;
    s.live.push_back(r);
  }
  while (!s.live.empty()) {
    s.batch.clear();
    for (int r : s.live) {
      const size_t base = static_cast<size_t>(r) * static_cast<size_t>(cap);
      int& c = s.count[static_cast<size_t>(r)];
      const int room = std::min(s.round[static_cast<size_t>(r)], cap - c);
      s.transmittance_before[static_cast<size_t>(r)] = s.shade[static_cast<size_t>(r)].transmittance;
      const SampleSpan span{s.t_start.data() + base + c, s.t_end.data() + base + c, s.pos.data() + 3 * (base + c), room};
      const int k = march_ray_segment(rays[r].origin, rays[r].dir, march.t_far, 0.0f, &model.occupancy, march.spacing,
                                      room, s.cursor[static_cast<size_t>(r)], span);
      for (int i = 0; i < k; ++i) s.batch.add(s.pos.data() + 3 * (base + c + i), rays[r].dir, r, c + i);
      c += k;
      s.last[static_cast<size_t>(r)] = k;
    }
    s.batch.evaluate(model, opt, cap, s.t_start.data(), s.t_end.data(), s.sigma.data(), s.rgb.data(), s.shade.data());
    // Retire rays that are opaque, finished, or out of sample slots.
    size_t keep = 0;
    for (int r : s.live) {
      const RayMarchCursor& cur = s.cursor[static_cast<size_t>(r)];
      const int c = s.count[static_cast<size_t>(r)];
      if (s.shade[static_cast<size_t>(r)].transmittance >= opt.transmittance_min && !cur.done && c < cap) {
        const size_t ri = static_cast<size_t>(r);
        s.round[ri] = next_round_samples_from_last(s.transmittance_before[ri], s.shade[ri].transmittance, s.last[ri],
                                                   s.shade[ri].last_optical_depth, opt.transmittance_min,
                                                   kMinRoundSamples, opt.segment_samples);
        s.live[keep++] = r;
        continue;
      }
      const size_t base = static_cast<size_t>(r) * static_cast<size_t>(cap);
      out[r] = finish_ray(c, s.sigma.data() + base, s.rgb.data() + 3 * base, s.t_start.data() + base,
                          s.t_end.data() + base, model.background, opt.transmittance_min, s.weights.data() + base);
    }
    s.live.resize(keep);
  }
}

}  // namespace

void SampleBatch::clear() { pos.clear(), dir.clear(), ray.clear(), slot.clear(); }

void SampleBatch::add(const float* position_work, const Eigen::Vector3f& direction, int ray_index, int slot_index) {
  pos.push_back(grid_coord_from_work(Eigen::Vector3f(position_work[0], position_work[1], position_work[2])));
  dir.push_back(direction);
  ray.push_back(ray_index);
  slot.push_back(slot_index);
}

void SampleBatch::evaluate(const Model& model, const FieldRenderOptions& options, int slots_per_ray,
                           const float* t_start, const float* t_end, float* sigma_out, float* rgb_out,
                           RayShade* shade) {
  const size_t n = pos.size();
  if (n == 0) return;
  const auto geo = static_cast<size_t>(model.field.config().geo_feature_dims);
  sigma.resize(n);
  features.resize(n * geo);
  model.field.forward_density_features(pos, sigma, features);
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
  if (!color_sample.empty()) model.field.forward_color(features, dir, color_sample, rgb);  // read in place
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

void render_rays(const Model& model, const std::vector<Ray>& rays, std::vector<RenderedRay>& out,
                 const FieldRenderOptions& options) {
  out.resize(rays.size());
  for_each_ray_tile<TileScratch>(static_cast<std::int64_t>(rays.size()), options.tile_rays,
                                 model.march.max_samples_per_ray, [&](std::int64_t first, int k, TileScratch& scratch) {
                                   render_tile(model, rays.data() + first, k, out.data() + first, options, scratch);
                                 });
}

void assemble_view(int w, int h, const std::vector<RenderedRay>& out, RenderedView& view) {
  view.rgb = Image8(w, h);
  view.depth_z = ImageF(w, h, 1);
  view.depth_z.channel_names = {"Z"};
  view.opacity = ImageF(w, h, 1);
  view.t_low = ImageF(w, h, 1);
  view.t_high = ImageF(w, h, 1);
  view.t_mid = ImageF(w, h, 1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      const RenderedRay& r = out[i];
      std::uint8_t* p = view.rgb.pixel(u, v);
      for (int c = 0; c < 3; ++c)
        p[c] = static_cast<std::uint8_t>(std::clamp(std::lround(r.rgb[c] * 255.0f), 0L, 255L));
      view.depth_z.at(u, v) = std::isfinite(r.t_mid) ? r.t_mid * view.rays[i].depth_z_per_t
                                                    : std::numeric_limits<float>::infinity();
      view.opacity.at(u, v) = r.opacity;
      view.t_low.at(u, v) = r.t_low;
      view.t_high.at(u, v) = r.t_high;
      view.t_mid.at(u, v) = r.t_mid;
    }
  }
}

RenderedView render_view(const Model& model, const Camera& camera, const Rigid3d& cam_from_world,
                         const FieldRenderOptions& options) {
  RenderedView view;
  const int w = camera.width, h = camera.height;
  const RayGenerator gen(camera, cam_from_world, model.work_from_world);
  view.rays.resize(static_cast<size_t>(w) * h);
  parallel_for(0, h, 4, [&](std::int64_t v) {
    for (int u = 0; u < w; ++u) view.rays[static_cast<size_t>(v) * w + u] = gen.pixel_center_ray(u, static_cast<int>(v));
  });
  std::vector<RenderedRay> out;
  render_rays(model, view.rays, out, options);
  assemble_view(w, h, out, view);
  return view;
}

double psnr(const Image8& a, const Image8& b) {
  ADF_CHECK(a.width == b.width && a.height == b.height, "psnr: image sizes differ");
  double se = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = (static_cast<double>(a.rgb[i]) - static_cast<double>(b.rgb[i])) / 255.0;
    se += d * d;
  }
  const double mse = se / static_cast<double>(a.rgb.size());
  return mse > 0.0 ? -10.0 * std::log10(mse) : 99.0;
}

}  // namespace adf::field
