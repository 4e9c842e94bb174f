#include "adf/geometry/hybrid_renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/contraction.h"
#include "adf/field/ray_quantiles.h"
#include "adf/field/ray_tiles.h"
#include "adf/field/round_size.h"
#include "adf/field/volume_render.h"
#include "adf/geometry/model_mesh.h"
#include "hybrid_mesh_hits.h"

namespace adf {
namespace {

constexpr const char* kOptionsName = "hybrid render options";

// Samples per ray per wavefront round of the fast path (a ray's march resumes exactly, so this
// changes only when the tail switch is noticed: at most this many fine samples late).
constexpr int kRoundSamples = 16;
// A fast-path ray's first round covers the band in front of the hit and the surface of a sharp
// field; later rounds are sized by field::next_round_samples, at least kMinRoundSamples.
constexpr int kFirstRoundSamples = 8;
constexpr int kMinRoundSamples = 4;

enum class Outcome : std::uint8_t { Mesh, Miss, Band, Front };

// Per-thread storage of one tile (every ray owns max_samples_per_ray slots).
struct HybridScratch {
  int max_per_ray = 0;
  std::vector<float> t_start, t_end, pos, sigma, rgb, weights;
  std::vector<float> origins, dirs, t_hit;
  std::vector<int> count, live, round, last;  // per ray: samples so far, next round's, last round's
  std::vector<field::RayMarchCursor> cursor;
  std::vector<field::RayShade> shade;
  std::vector<float> transmittance_before, band_end;
  field::SampleBatch batch;

  void reserve(int tile, int max_samples) {
    max_per_ray = max_samples;
    const size_t n = static_cast<size_t>(tile) * static_cast<size_t>(max_samples);
    t_start.resize(n), t_end.resize(n), pos.resize(3 * n), sigma.resize(n), rgb.resize(3 * n), weights.resize(n);
    const size_t t = static_cast<size_t>(tile);
    origins.resize(3 * t), dirs.resize(3 * t), t_hit.resize(t);
    count.resize(t), round.resize(t), last.resize(t), cursor.resize(t);
    shade.resize(t), transmittance_before.resize(t), band_end.resize(t);
  }
};

// Whether the occupancy grid has an occupied sample on the ray in [t_near, t_end).
bool occupied_before(const field::Model& model, const Ray& ray, float t_end) {
  if (!(t_end > model.march.t_near)) return false;
  field::RayMarchCursor cursor{model.march.t_near, false, false};
  return field::march_ray_segment(ray.origin, ray.dir, t_end, 0.0f, &model.occupancy, model.march.spacing, 1, cursor,
                                  field::SampleSpan{}) > 0;
}

// Working units of the band in front of a hit at x_hit: the mesh comes from a lattice whose
// cells stretch like |x|_inf^2 beyond the unit box (the background mesh is extracted in the
// contracted cube, model_mesh.h), so the band does too.
float band_at(const HybridRenderOptions& opt, const Ray& ray, float t_hit) {
  const float m = std::max(1.0f, field::inf_norm(ray.origin + t_hit * ray.dir));
  return opt.band * m * m;
}

// The lattice `scale` times coarser than `spacing` (every step bound scaled).
field::SampleSpacing coarser(field::SampleSpacing spacing, int scale) {
  const auto k = static_cast<float>(scale);
  spacing.dt_min *= k, spacing.cone_angle *= k, spacing.contracted_dt *= k;
  spacing.dt_max = std::max(spacing.dt_max, spacing.dt_min);
  return spacing;
}

// Marches the live rays of s (cursor, count, transmittance and band_end set) to the end and
// writes their outputs. A guided ray (band_end finite) whose transmittance is still above
// 1 - min_band_opacity once past band_end gets Outcome::Band and no output; an unguided one
// (band_end = -inf) has no such check. Past band_end with transmittance below
// tail_transmittance, every ray is marched on the tail's coarser lattice.
void march_live(const field::Model& model, const HybridRenderOptions& opt, const Ray* rays,
                field::RenderedRay* out, Outcome* outcome, HybridScratch& s) {
  const field::RayMarchOptions& march = model.march;
  const int cap = s.max_per_ray;
  const float band_transmittance = 1.0f - opt.min_band_opacity;
  const field::SampleSpacing tail_spacing = coarser(march.spacing, opt.tail_step_scale);
  const field::SampleSpacing band_spacing = coarser(march.spacing, opt.band_step_scale);
  while (!s.live.empty()) {
    s.batch.clear();
    for (int r : s.live) {
      const size_t ri = static_cast<size_t>(r);
      const size_t base = ri * static_cast<size_t>(cap);
      int& c = s.count[ri];
      // Rounds of at most kRoundSamples: the tail switch below is decided once a round.
      const int room = std::min({s.round[ri], kRoundSamples, cap - c});
      s.transmittance_before[ri] = s.shade[ri].transmittance;
      const field::SampleSpan span{s.t_start.data() + base + c, s.t_end.data() + base + c,
                                   s.pos.data() + 3 * (base + static_cast<size_t>(c)), room};
      // Past the band with at most tail_transmittance of the light left, every quantile up to
      // 1 - tail_transmittance is fixed: the rest is marched on the coarser lattice.
      const bool tail = s.cursor[ri].t >= s.band_end[ri] && s.shade[ri].transmittance < opt.tail_transmittance;
      const bool guided = std::isfinite(s.band_end[ri]);
      const field::SampleSpacing& spacing = tail ? tail_spacing : guided ? band_spacing : march.spacing;
      const int k = field::march_ray_segment(rays[r].origin, rays[r].dir, march.t_far, 0.0f, &model.occupancy,
                                             spacing, room, s.cursor[ri], span);
      for (int i = 0; i < k; ++i)
        s.batch.add(s.pos.data() + 3 * (base + static_cast<size_t>(c + i)), rays[r].dir, r, c + i);
      c += k;
      s.last[ri] = k;
    }
    s.batch.evaluate(model, opt.field, cap, s.t_start.data(), s.t_end.data(), s.sigma.data(), s.rgb.data(),
                     s.shade.data());
    size_t keep = 0;
    for (int r : s.live) {
      const size_t ri = static_cast<size_t>(r);
      const field::RayMarchCursor& cur = s.cursor[ri];
      const int c = s.count[ri];
      const float T = s.shade[ri].transmittance;
      const bool guided = std::isfinite(s.band_end[ri]);
      const bool past_band = cur.done || c >= cap || cur.t >= s.band_end[ri];
      if (guided && past_band && T > band_transmittance) {  // the field is not opaque where the mesh is
        outcome[r] = Outcome::Band;
        continue;
      }
      if (T >= opt.field.transmittance_min && !cur.done && c < cap) {
        s.round[ri] = field::next_round_samples_from_last(s.transmittance_before[ri], T, s.last[ri],
                                                          s.shade[ri].last_optical_depth, opt.field.transmittance_min,
                                                          kMinRoundSamples, opt.field.segment_samples);
        s.live[keep++] = r;
        continue;
      }
      const size_t base = ri * static_cast<size_t>(cap);
      const float* ts = s.t_start.data() + base;
      const float* te = s.t_end.data() + base;
      float* w = s.weights.data() + base;
      const field::RayComposite<float> comp =
          field::composite_ray<float>(c, s.sigma.data() + base, s.rgb.data() + 3 * base, ts, te, model.background,
                                      opt.field.transmittance_min, w);
      field::RenderedRay& o = out[r];
      o.rgb = comp.rgb;
      o.opacity = comp.opacity;
      o.t_expected = comp.opacity > 0.0f ? comp.depth_expected / comp.opacity : 0.0f;
      o.t_mid = field::weight_quantile<float>(c, w, ts, te, 0.5f);
      o.t_low = field::weight_quantile<float>(c, w, ts, te, 0.1f);
      o.t_high = field::weight_quantile<float>(c, w, ts, te, 0.9f);
      o.n_samples = c;
    }
    s.live.resize(keep);
  }
}

void start_ray(HybridScratch& s, int r, float t_begin, float band_end) {
  const size_t ri = static_cast<size_t>(r);
  s.count[ri] = 0;
  s.cursor[ri] = field::RayMarchCursor{t_begin, false, false};
  s.shade[ri] = field::RayShade{};
  s.round[ri] = kFirstRoundSamples;
  s.band_end[ri] = band_end;
  s.live.push_back(r);
}

// The fast path: rays that hit the mesh start a band in front of the hit.
void render_tile(const field::Model& model, const MeshHitFinder& finder, const HybridRenderOptions& opt,
                 const Ray* rays, int n, field::RenderedRay* out, Outcome* outcome, HybridScratch& s) {
  const field::RayMarchOptions& march = model.march;
  for (int r = 0; r < n; ++r)
    for (int k = 0; k < 3; ++k) {
      s.origins[static_cast<size_t>(3 * r + k)] = rays[r].origin[k];
      s.dirs[static_cast<size_t>(3 * r + k)] = rays[r].dir[k];
    }
  finder.first_hits(n, s.origins.data(), s.dirs.data(), march.t_near, march.t_far, s.t_hit.data());
  s.live.clear();
  for (int r = 0; r < n; ++r) {
    const float t_hit = s.t_hit[static_cast<size_t>(r)];
    if (!std::isfinite(t_hit)) {
      outcome[r] = Outcome::Miss;
      continue;
    }
    const float band = band_at(opt, rays[r], t_hit);
    const float t_begin = std::max(march.t_near, t_hit - band);
    if (opt.check_front && occupied_before(model, rays[r], t_begin)) {
      outcome[r] = Outcome::Front;
      continue;
    }
    outcome[r] = Outcome::Mesh;
    start_ray(s, r, t_begin, t_hit + band);
  }
  march_live(model, opt, rays, out, outcome, s);
}

// The fallback: occupancy-grid marching from t_near as field::render_rays, with the tail.
void render_tile_unguided(const field::Model& model, const HybridRenderOptions& opt, const Ray* rays, int n,
                          field::RenderedRay* out, HybridScratch& s) {
  s.live.clear();
  for (int r = 0; r < n; ++r) start_ray(s, r, model.march.t_near, -std::numeric_limits<float>::infinity());
  thread_local std::vector<Outcome> unused;
  unused.resize(static_cast<size_t>(n));
  march_live(model, opt, rays, out, unused.data(), s);
}

template <typename TileFn>
void for_each_tile(const field::Model& model, int tile, std::int64_t n, const TileFn& fn) {
  field::for_each_ray_tile<HybridScratch>(n, tile, model.march.max_samples_per_ray, fn);
}

}  // namespace

void HybridRenderOptions::check() const {
  if (!(band > 0.0f) || !std::isfinite(band))
    throw_input_error(kOptionsName, "band", "expected a finite distance > 0 (working units)");
  if (!(min_band_opacity > 0.0f && min_band_opacity <= 1.0f))
    throw_input_error(kOptionsName, "min_band_opacity", "expected a value in (0, 1]");
  if (!(field.transmittance_min > 0.0f && field.transmittance_min < 1.0f))
    throw_input_error(kOptionsName, "field.transmittance_min", "expected a value in (0, 1)");
  if (field.segment_samples < 1) throw_input_error(kOptionsName, "field.segment_samples", "expected >= 1");
  if (field.tile_rays < 1) throw_input_error(kOptionsName, "field.tile_rays", "expected >= 1");
  if (!(tail_transmittance >= 0.0f && tail_transmittance <= 0.1f))
    throw_input_error(kOptionsName, "tail_transmittance", "expected a value in [0, 0.1] (t_high needs weight 0.9)");
  if (band_step_scale < 1 || band_step_scale > 8)
    throw_input_error(kOptionsName, "band_step_scale", "expected an integer in [1, 8]");
  if (tail_step_scale < 1 || tail_step_scale > 64)
    throw_input_error(kOptionsName, "tail_step_scale", "expected an integer in [1, 64]");
}

HybridRenderer::HybridRenderer(const field::Model& model, const TriangleMesh& mesh_world,
                               const HybridRenderOptions& options)
    : model_(&model), options_(options) {
  options_.check();
  if (mesh_world.empty()) throw_input_error("hybrid renderer", "mesh", "expected a mesh with triangles");
  hits_ = std::make_unique<MeshHitFinder>(transform_mesh(mesh_world, model.work_from_world));
}

HybridRenderer::~HybridRenderer() = default;
HybridRenderer::HybridRenderer(HybridRenderer&&) noexcept = default;

void HybridRenderer::render_rays(const std::vector<Ray>& rays, std::vector<field::RenderedRay>& out,
                                 HybridStats* stats) const {
  const field::Model& model = *model_;
  out.assign(rays.size(), field::RenderedRay{});
  std::vector<Outcome> outcome(rays.size(), Outcome::Mesh);
  const std::int64_t n = static_cast<std::int64_t>(rays.size());
  const int tile = options_.field.tile_rays;
  for_each_tile(model, tile, n, [&](std::int64_t b, int k, HybridScratch& scratch) {
    render_tile(model, *hits_, options_, rays.data() + b, k, out.data() + b, outcome.data() + b, scratch);
  });
  // Occupancy-grid marching from t_near for every ray the mesh could not vouch for.
  std::vector<size_t> fallback;
  HybridStats st;
  st.rays = n;
  for (size_t i = 0; i < rays.size(); ++i) {
    switch (outcome[i]) {
      case Outcome::Mesh: ++st.mesh_rays; continue;
      case Outcome::Miss: ++st.fallback_miss; break;
      case Outcome::Band: ++st.fallback_band; break;
      case Outcome::Front: ++st.fallback_front; break;
    }
    fallback.push_back(i);
  }
  if (!fallback.empty()) {
    std::vector<Ray> sub(fallback.size());
    for (size_t j = 0; j < fallback.size(); ++j) sub[j] = rays[fallback[j]];
    std::vector<field::RenderedRay> sub_out(sub.size());
    for_each_tile(model, tile, static_cast<std::int64_t>(sub.size()), [&](std::int64_t b, int k, HybridScratch& scratch) {
      render_tile_unguided(model, options_, sub.data() + b, k, sub_out.data() + b, scratch);
    });
    for (size_t j = 0; j < fallback.size(); ++j) out[fallback[j]] = sub_out[j];
  }
  if (stats) *stats = st;
}

field::RenderedView HybridRenderer::render_view(const Camera& camera, const Rigid3d& cam_from_world,
                                                HybridStats* stats) const {
  field::RenderedView view;
  const int w = camera.width, h = camera.height;
  const RayGenerator gen(camera, cam_from_world, model_->work_from_world);
  view.rays.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  parallel_for(0, h, 4, [&](std::int64_t v) {
    for (int u = 0; u < w; ++u)
      view.rays[static_cast<size_t>(v) * static_cast<size_t>(w) + static_cast<size_t>(u)] =
          gen.pixel_center_ray(u, static_cast<int>(v));
  });
  std::vector<field::RenderedRay> out;
  render_rays(view.rays, out, stats);
  field::assemble_view(w, h, out, view);
  return view;
}

}  // namespace adf
