#include "adf/field/field_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/wavefront.h"

namespace adf::field {
namespace {

// Smallest later round of a ray (round_size.h): a few samples, so that a round still batches
// thousands of samples per pool.
constexpr int kMinRoundSamples = 4;

// Occupancy-grid marching from t_near on march's lattice (its step table crosses the empty
// runs): the reference ray policy (wavefront.h).
class FieldMarchPolicy {
 public:
  FieldMarchPolicy(const RenderModel& model, const FieldRenderOptions& options, const Ray* rays,
                   RenderedRay* out)
      : model_(model), options_(options), rays_(rays), out_(out) {}
  static constexpr bool kColor = true;
  const Ray& ray(int item) const { return rays_[item]; }
  float t_far(int) const { return model_.march().t_far; }
  int max_samples(int) const { return model_.march().max_samples_per_ray; }
  RayMarchCursor start(int) const { return {model_.march().t_near, false, false, model_.step_table()}; }
  int first_round() const { return options_.segment_samples; }
  int min_round() const { return kMinRoundSamples; }
  int max_round() const { return options_.segment_samples; }
  const SampleSpacing& spacing(int, const RayMarchCursor&, const RayShade&) const {
    return model_.march().spacing;
  }
  bool drop(int, const RayMarchCursor&, bool, float) const { return false; }
  void finish(int item, const MarchedRay& samples) const {
    out_[item] = samples.finish(model_.background(), options_.transmittance_min);
  }

 private:
  const RenderModel& model_;
  const FieldRenderOptions& options_;
  const Ray* rays_;
  RenderedRay* out_;
};

struct RenderScratch {
  WavefrontSlots slots;
  bool fits(int n_slots, int max_per_ray, int) const {
    return slots.slots() == n_slots && slots.max_per_ray == max_per_ray;
  }
  void reserve(int n_slots, int max_per_ray, int) { slots.reserve(n_slots, max_per_ray); }
};

}  // namespace

void render_rays(const RenderModel& model, const std::vector<Ray>& rays, std::vector<RenderedRay>& out,
                 const FieldRenderOptions& options) {
  out.resize(rays.size());
  for_each_ray_task<RenderScratch>(static_cast<std::int64_t>(rays.size()), options.tile_rays,
                                   model.march().max_samples_per_ray,
                                   [&](std::int64_t first, int k, RenderScratch& scratch) {
                                     FieldMarchPolicy policy(model, options, rays.data() + first, out.data() + first);
                                     run_wavefront(model, options, k, policy, scratch.slots);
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

RenderedView render_view(const RenderModel& model, const Camera& camera, const Rigid3d& cam_from_world,
                         const FieldRenderOptions& options) {
  RenderedView view;
  const int w = camera.width, h = camera.height;
  const RayGenerator gen(camera, cam_from_world, model.work_from_world());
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
