#include "adf/geometry/hybrid_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/contraction.h"
#include "adf/field/wavefront.h"
#include "adf/geometry/model_mesh.h"
#include "adf/geometry/occupancy_boxes.h"
#include "hybrid_mesh_hits.h"

namespace adf {
namespace {

constexpr const char* kOptionsName = "hybrid render options";

enum class Outcome : std::uint8_t { Mesh, Miss, Band, Front };

// A ray waiting for a slot: where its march starts and the end of its band (-inf: unguided).
struct QueuedRay {
  int ray = 0;
  float t_begin = 0.0f;
  float band_end = 0.0f;
};

// Per-thread storage: the pool of ray slots (wavefront.h) and the task's rays (mesh casts, queue).
struct HybridScratch {
  field::WavefrontSlots slots;
  std::vector<float> origins, dirs, t_hit;  // per ray of the task
  std::vector<MeshRay> front;               // per ray of the task: [t_near, t_begin]
  std::vector<std::uint8_t> front_may;      // OccupancyBoxes' answer for it
  std::vector<QueuedRay> queue;

  bool fits(int n_slots, int max_per_ray, int task_rays) const {
    return slots.slots() == n_slots && slots.max_per_ray == max_per_ray && static_cast<int>(t_hit.size()) >= task_rays;
  }
  void reserve(int n_slots, int max_per_ray, int task_rays) {
    slots.reserve(n_slots, max_per_ray);
    const auto t = static_cast<size_t>(task_rays);
    origins.resize(3 * t), dirs.resize(3 * t), t_hit.resize(t), front.resize(t), front_may.resize(t);
  }
};

// Where the first occupied sample of the occupancy grid on the ray in [t_near, t_end) starts;
// +inf when there is none.
float first_occupied_before(const field::RenderModel& model, const Ray& ray, float t_end) {
  constexpr float kNone = std::numeric_limits<float>::infinity();
  if (!(t_end > model.march().t_near)) return kNone;
  field::RayMarchCursor cursor{model.march().t_near, false, false, model.step_table()};
  float t_start = 0.0f, t_stop = 0.0f, x[3];
  return field::march_ray_segment(ray.origin, ray.dir, t_end, 0.0f, &model.occupancy(), model.march().spacing,
                                  1, cursor, field::SampleSpan{&t_start, &t_stop, x, 1}) > 0
             ? t_start
             : kNone;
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

// The ray policy (wavefront.h) of the queued rays: a guided ray (band_end finite) starts in
// front of its mesh hit and marches the band's lattice; once past band_end with its
// transmittance still above 1 - min_band_opacity it is dropped with Outcome::Band (the field is
// not opaque where the mesh is). An unguided one (band_end = -inf: the fallback) starts on
// march's lattice, with its step table, and is never dropped. Past band_end with transmittance
// below tail_transmittance, every ray marches the tail's coarser lattice.
class QueuePolicy {
 public:
  QueuePolicy(const field::RenderModel& model, const HybridRenderOptions& opt, const Ray* rays,
              const std::vector<QueuedRay>& queue, field::RenderedRay* out, Outcome* outcome)
      : model_(model), opt_(opt), rays_(rays), queue_(queue), out_(out), outcome_(outcome),
        band_transmittance_(1.0f - opt.min_band_opacity),
        tail_spacing_(coarser(model.march().spacing, opt.tail_step_scale)),
        band_spacing_(coarser(model.march().spacing, opt.band_step_scale)) {}

  static constexpr bool kColor = true;
  const Ray& ray(int item) const { return rays_[queued(item).ray]; }
  float t_far(int) const { return model_.march().t_far; }
  int max_samples(int) const { return model_.march().max_samples_per_ray; }
  // Unguided rays start on march's lattice from t_near (t_near itself, or a front ray's first
  // occupied sample): its table crosses their empty runs. Guided rays start elsewhere.
  field::RayMarchCursor start(int item) const {
    const QueuedRay& q = queued(item);
    return {q.t_begin, false, false, guided(q) ? nullptr : model_.step_table()};
  }
  int first_round() const { return opt_.first_round_samples; }
  int min_round() const { return opt_.min_round_samples; }
  // A round is at most max_round_samples: the tail switch is decided once a round.
  int max_round() const { return opt_.max_round_samples; }
  // Past the band with at most tail_transmittance of the light left, every quantile up to
  // 1 - tail_transmittance is fixed: the rest is marched on the coarser lattice.
  const field::SampleSpacing& spacing(int item, const field::RayMarchCursor& cursor, const field::RayShade& shade) const {
    const QueuedRay& q = queued(item);
    if (cursor.t >= q.band_end && shade.transmittance < opt_.tail_transmittance) return tail_spacing_;
    return guided(q) ? band_spacing_ : model_.march().spacing;
  }
  bool drop(int item, const field::RayMarchCursor& cursor, bool exhausted, float transmittance) const {
    const QueuedRay& q = queued(item);
    if (!guided(q) || !(exhausted || cursor.t >= q.band_end) || !(transmittance > band_transmittance_)) return false;
    outcome_[q.ray] = Outcome::Band;
    return true;
  }
  void finish(int item, const field::MarchedRay& samples) const {
    out_[queued(item).ray] = samples.finish(model_.background(), opt_.field.transmittance_min);
  }

 private:
  const QueuedRay& queued(int item) const { return queue_[static_cast<size_t>(item)]; }
  static bool guided(const QueuedRay& q) { return std::isfinite(q.band_end); }

  const field::RenderModel& model_;
  const HybridRenderOptions& opt_;
  const Ray* rays_;
  const std::vector<QueuedRay>& queue_;
  field::RenderedRay* out_;
  Outcome* outcome_;
  float band_transmittance_;
  field::SampleSpacing tail_spacing_, band_spacing_;
};

// Marches every ray of s.queue to the end and writes its outputs (or Outcome::Band).
void march_queue(const field::RenderModel& model, const HybridRenderOptions& opt, const Ray* rays,
                 field::RenderedRay* out, Outcome* outcome, HybridScratch& s) {
  QueuePolicy policy(model, opt, rays, s.queue, out, outcome);
  field::run_wavefront(model, opt.field, static_cast<int>(s.queue.size()), policy, s.slots);
}

// The fast path over rays [0, n): rays that hit the mesh start a band in front of the hit; the
// others get their fallback outcome and, for Outcome::Front, in fallback_start where the first
// occupied sample in front of the band starts.
void render_task(const field::RenderModel& model, const MeshHitFinder& finder, const OccupancyBoxes& boxes,
                 const HybridRenderOptions& opt, const Ray* rays, int n, field::RenderedRay* out, Outcome* outcome,
                 float* fallback_start, HybridScratch& s) {
  const field::RayMarchOptions& march = model.march();
  for (int r = 0; r < n; ++r)
    for (int a = 0; a < 3; ++a) {
      s.origins[static_cast<size_t>(3 * r + a)] = rays[r].origin[a];
      s.dirs[static_cast<size_t>(3 * r + a)] = rays[r].dir[a];
    }
  finder.first_hits(n, s.origins.data(), s.dirs.data(), march.t_near, march.t_far, s.t_hit.data());
  // The front of each hit ray, [t_near, t_begin], through the occupied-block filter in one batch.
  for (int r = 0; r < n; ++r) {
    const auto k = static_cast<size_t>(r);
    const float t_hit = s.t_hit[k];
    const float t_begin = std::isfinite(t_hit) ? std::max(march.t_near, t_hit - band_at(opt, rays[r], t_hit)) : march.t_near;
    s.front[k] = MeshRay{rays[r].origin, rays[r].dir, march.t_near, t_begin};
  }
  if (opt.check_front)
    boxes.may_touch_occupied(std::span<const MeshRay>(s.front.data(), static_cast<size_t>(n)),
                             std::span<std::uint8_t>(s.front_may.data(), static_cast<size_t>(n)));
  s.queue.clear();
  for (int r = 0; r < n; ++r) {
    const float t_hit = s.t_hit[static_cast<size_t>(r)];
    if (!std::isfinite(t_hit)) {
      outcome[r] = Outcome::Miss;
      continue;
    }
    const float band = band_at(opt, rays[r], t_hit);
    const float t_begin = s.front[static_cast<size_t>(r)].t_far;
    // Filters first, cheapest first (occupied-block cubes, then the DDA: no lattice walk); the
    // exact march only for the rays both flag.
    if (opt.check_front && s.front_may[static_cast<size_t>(r)] &&
        field::may_have_occupied_sample(rays[r].origin, rays[r].dir, march.t_near, t_begin, model.occupancy(),
                                        march.spacing)) {
      const float t_occupied = first_occupied_before(model, rays[r], t_begin);
      if (std::isfinite(t_occupied)) {
        outcome[r] = Outcome::Front;
        fallback_start[r] = t_occupied;
        continue;
      }
    }
    outcome[r] = Outcome::Mesh;
    s.queue.push_back({r, t_begin, t_hit + band});
  }
  march_queue(model, opt, rays, out, outcome, s);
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
  if (first_round_samples < 1 || first_round_samples > 64)
    throw_input_error(kOptionsName, "first_round_samples", "expected an integer in [1, 64]");
  if (min_round_samples < 1 || min_round_samples > 64)
    throw_input_error(kOptionsName, "min_round_samples", "expected an integer in [1, 64]");
  if (max_round_samples < min_round_samples || max_round_samples > 64)
    throw_input_error(kOptionsName, "max_round_samples", "expected an integer in [min_round_samples, 64]");
  if (tail_step_scale < 1 || tail_step_scale > 64)
    throw_input_error(kOptionsName, "tail_step_scale", "expected an integer in [1, 64]");
}

HybridRenderer::HybridRenderer(const field::RenderModel& model, const TriangleMesh& mesh_world,
                               const HybridRenderOptions& options)
    : HybridRenderer(model, make_work_scene(model, mesh_world, "hybrid renderer"), options) {}

HybridRenderer::HybridRenderer(const field::RenderModel& model, std::shared_ptr<const EmbreeScene> scene_work,
                               const HybridRenderOptions& options)
    : model_(&model), options_(options) {
  options_.check();
  ADF_CHECK(scene_work != nullptr, "hybrid renderer without a scene");
  hits_ = std::make_unique<MeshHitFinder>(std::move(scene_work));
  boxes_ = std::make_unique<OccupancyBoxes>(model.occupancy());
}

HybridRenderer::~HybridRenderer() = default;
HybridRenderer::HybridRenderer(HybridRenderer&&) noexcept = default;

void HybridRenderer::render_rays(const std::vector<Ray>& rays, std::vector<field::RenderedRay>& out,
                                 HybridStats* stats) const {
  render_rays(rays, options_, out, stats);
}

void HybridRenderer::render_rays(const std::vector<Ray>& rays, const HybridRenderOptions& options,
                                 std::vector<field::RenderedRay>& out, HybridStats* stats) const {
  const field::RenderModel& model = *model_;
  out.assign(rays.size(), field::RenderedRay{});
  std::vector<Outcome> outcome(rays.size(), Outcome::Mesh);
  std::vector<float> fallback_start(rays.size(), model.march().t_near);
  const std::int64_t n = static_cast<std::int64_t>(rays.size());
  const int slots = options.field.tile_rays;
  field::for_each_ray_task<HybridScratch>(n, slots, model.march().max_samples_per_ray, [&](std::int64_t b, int k, HybridScratch& scratch) {
    render_task(model, *hits_, *boxes_, options, rays.data() + b, k, out.data() + b, outcome.data() + b,
                fallback_start.data() + b, scratch);
  });
  // Occupancy-grid marching for every ray the mesh could not vouch for: from t_near, or for a
  // front ray from its first occupied sample (nothing is sampled in front of it, and the lattice
  // is the same: jitter 0).
  std::vector<size_t> fallback;
  HybridStats st;
  st.rays = n;
  for (size_t i = 0; i < rays.size(); ++i) {
    switch (outcome[i]) {
      case Outcome::Mesh: ++st.mesh_rays; continue;
      case Outcome::Miss: ++st.fallback_miss; break;
      case Outcome::Band: ++st.fallback_band; fallback_start[i] = model.march().t_near; break;
      case Outcome::Front: ++st.fallback_front; break;
    }
    fallback.push_back(i);
  }
  if (!fallback.empty()) {
    std::vector<Outcome> unused(rays.size());
    const auto n_fallback = static_cast<std::int64_t>(fallback.size());
    field::for_each_ray_task<HybridScratch>(n_fallback, slots, model.march().max_samples_per_ray, [&](std::int64_t b, int k, HybridScratch& scratch) {
      scratch.queue.clear();
      for (int j = 0; j < k; ++j) {
        const auto i = static_cast<int>(fallback[static_cast<size_t>(b + j)]);
        scratch.queue.push_back({i, fallback_start[static_cast<size_t>(i)], -std::numeric_limits<float>::infinity()});
      }
      march_queue(model, options, rays.data(), out.data(), unused.data(), scratch);
    });
  }
  if (stats) *stats = st;
}

field::RenderedView HybridRenderer::render_view(const Camera& camera, const Rigid3d& cam_from_world,
                                                HybridStats* stats) const {
  return render_view(camera, cam_from_world, options_, stats);
}

field::RenderedView HybridRenderer::render_view(const Camera& camera, const Rigid3d& cam_from_world,
                                                const HybridRenderOptions& options, HybridStats* stats) const {
  if (&options != &options_) options.check();
  field::RenderedView view;
  const int w = camera.width, h = camera.height;
  const RayGenerator gen(camera, cam_from_world, model_->work_from_world());
  view.rays.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  parallel_for(0, h, 4, [&](std::int64_t v) {
    for (int u = 0; u < w; ++u)
      view.rays[static_cast<size_t>(v) * static_cast<size_t>(w) + static_cast<size_t>(u)] =
          gen.pixel_center_ray(u, static_cast<int>(v));
  });
  std::vector<field::RenderedRay> out;
  render_rays(view.rays, options, out, stats);
  field::assemble_view(w, h, out, view);
  return view;
}

}  // namespace adf
