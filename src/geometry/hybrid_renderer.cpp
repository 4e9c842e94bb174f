#include "adf/geometry/hybrid_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/contraction.h"
#include "adf/field/round_size.h"
#include "adf/geometry/model_mesh.h"
#include "adf/geometry/occupancy_boxes.h"
#include "hybrid_mesh_hits.h"

namespace adf {
namespace {

constexpr const char* kOptionsName = "hybrid render options";

enum class Outcome : std::uint8_t { Mesh, Miss, Band, Front };

// Rays per parallel task: a task casts its rays against the mesh, then streams them through a
// pool of tile_rays ray slots (march_queue).
constexpr int kTaskTiles = 16;

// A ray waiting for a slot: where its march starts and the end of its band (-inf: unguided).
struct QueuedRay {
  int ray = 0;
  float t_begin = 0.0f;
  float band_end = 0.0f;
};

// Per-thread storage: the task's rays (mesh casts, queue) and the pool of ray slots, every slot
// owning max_per_ray sample slots.
struct HybridScratch {
  int max_per_ray = 0;
  std::vector<float> t_start, t_end, pos, sigma, rgb, weights;  // slot * max_per_ray + sample
  std::vector<float> origins, dirs, t_hit;                      // per ray of the task
  std::vector<MeshRay> front;                                   // per ray of the task: [t_near, t_begin]
  std::vector<std::uint8_t> front_may;                          // OccupancyBoxes' answer for it
  std::vector<QueuedRay> queue;
  std::vector<int> slot_ray, count, round, last;  // per slot: its ray, samples so far, next and last round's
  std::vector<field::RayMarchCursor> cursor;
  std::vector<field::RayShade> shade;
  std::vector<float> transmittance_before, band_end;
  std::vector<int> live, freed;  // slots marching, slots whose ray finished this round
  field::SampleBatch batch;

  void reserve(int slots, int max_samples, int task_rays) {
    max_per_ray = max_samples;
    const size_t n = static_cast<size_t>(slots) * static_cast<size_t>(max_samples);
    t_start.resize(n), t_end.resize(n), pos.resize(3 * n), sigma.resize(n), rgb.resize(3 * n), weights.resize(n);
    const size_t t = static_cast<size_t>(task_rays);
    origins.resize(3 * t), dirs.resize(3 * t), t_hit.resize(t), front.resize(t), front_may.resize(t);
    const size_t k = static_cast<size_t>(slots);
    slot_ray.resize(k), count.resize(k), round.resize(k), last.resize(k), cursor.resize(k);
    shade.resize(k), transmittance_before.resize(k), band_end.resize(k);
  }
  int slots() const { return static_cast<int>(count.size()); }
};

// Where the first occupied sample of the occupancy grid on the ray in [t_near, t_end) starts;
// +inf when there is none.
float first_occupied_before(const field::Model& model, const Ray& ray, float t_end) {
  constexpr float kNone = std::numeric_limits<float>::infinity();
  if (!(t_end > model.march.t_near)) return kNone;
  field::RayMarchCursor cursor{model.march.t_near, false, false, model.march_step_table.get()};
  float t_start = 0.0f, t_stop = 0.0f, x[3];
  return field::march_ray_segment(ray.origin, ray.dir, t_end, 0.0f, &model.occupancy, model.march.spacing, 1, cursor,
                                  field::SampleSpan{&t_start, &t_stop, x, 1}) > 0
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

// Puts the next queued ray into `slot`.
void admit(const HybridRenderOptions& opt, const field::BoxStepTable* step_table, HybridScratch& s, const QueuedRay& q,
           int slot) {
  const auto k = static_cast<size_t>(slot);
  s.slot_ray[k] = q.ray;
  s.count[k] = 0;
  // Unguided rays start on march's lattice from t_near (t_near itself, or a front ray's first
  // occupied sample): its table crosses their empty runs. Guided rays start elsewhere.
  s.cursor[k] = field::RayMarchCursor{q.t_begin, false, false, std::isfinite(q.band_end) ? nullptr : step_table};
  s.shade[k] = field::RayShade{};
  s.round[k] = opt.first_round_samples;
  s.band_end[k] = q.band_end;
  s.live.push_back(slot);
}

// Marches every ray of s.queue to the end and writes its outputs, through the pool of slots:
// each round, every live slot marches its next samples and the network evaluates them all in one
// batch; a slot whose ray finished takes the next queued ray, so that rounds stay full until the
// queue runs dry (a ray's samples do not depend on the batching). A guided ray (band_end finite)
// whose transmittance is still above 1 - min_band_opacity once past band_end gets Outcome::Band
// and no output; an unguided one (band_end = -inf) has no such check. Past band_end with
// transmittance below tail_transmittance, every ray is marched on the tail's coarser lattice.
void march_queue(const field::Model& model, const HybridRenderOptions& opt, const Ray* rays,
                 field::RenderedRay* out, Outcome* outcome, HybridScratch& s) {
  const field::RayMarchOptions& march = model.march;
  const int cap = s.max_per_ray;
  const float band_transmittance = 1.0f - opt.min_band_opacity;
  const field::SampleSpacing tail_spacing = coarser(march.spacing, opt.tail_step_scale);
  const field::SampleSpacing band_spacing = coarser(march.spacing, opt.band_step_scale);
  size_t next = 0;
  s.live.clear();
  for (int slot = 0; slot < s.slots() && next < s.queue.size(); ++slot)
    admit(opt, model.march_step_table.get(), s, s.queue[next++], slot);
  while (!s.live.empty()) {
    s.batch.clear();
    for (int slot : s.live) {
      const size_t k = static_cast<size_t>(slot);
      const Ray& ray = rays[s.slot_ray[k]];
      const size_t base = k * static_cast<size_t>(cap);
      int& c = s.count[k];
      // A round is at most max_round_samples: the tail switch below is decided once a round.
      const int room = std::min({s.round[k], opt.max_round_samples, cap - c});
      s.transmittance_before[k] = s.shade[k].transmittance;
      const field::SampleSpan span{s.t_start.data() + base + c, s.t_end.data() + base + c,
                                   s.pos.data() + 3 * (base + static_cast<size_t>(c)), room};
      // Past the band with at most tail_transmittance of the light left, every quantile up to
      // 1 - tail_transmittance is fixed: the rest is marched on the coarser lattice.
      const bool tail = s.cursor[k].t >= s.band_end[k] && s.shade[k].transmittance < opt.tail_transmittance;
      const bool guided = std::isfinite(s.band_end[k]);
      const field::SampleSpacing& spacing = tail ? tail_spacing : guided ? band_spacing : march.spacing;
      const int n_new = field::march_ray_segment(ray.origin, ray.dir, march.t_far, 0.0f, &model.occupancy, spacing,
                                                 room, s.cursor[k], span);
      for (int i = 0; i < n_new; ++i)
        s.batch.add(s.pos.data() + 3 * (base + static_cast<size_t>(c + i)), ray.dir, slot, c + i);
      c += n_new;
      s.last[k] = n_new;
    }
    s.batch.evaluate(model, opt.field, cap, s.t_start.data(), s.t_end.data(), s.sigma.data(), s.rgb.data(),
                     s.shade.data());
    size_t keep = 0;
    s.freed.clear();
    for (int slot : s.live) {
      const size_t k = static_cast<size_t>(slot);
      const field::RayMarchCursor& cur = s.cursor[k];
      const int c = s.count[k];
      const float T = s.shade[k].transmittance;
      const bool guided = std::isfinite(s.band_end[k]);
      const bool past_band = cur.done || c >= cap || cur.t >= s.band_end[k];
      if (guided && past_band && T > band_transmittance) {  // the field is not opaque where the mesh is
        outcome[s.slot_ray[k]] = Outcome::Band;
        s.freed.push_back(slot);
        continue;
      }
      if (T >= opt.field.transmittance_min && !cur.done && c < cap) {
        s.round[k] = field::next_round_samples_from_last(s.transmittance_before[k], T, s.last[k],
                                                         s.shade[k].last_optical_depth, opt.field.transmittance_min,
                                                         opt.min_round_samples, opt.max_round_samples);
        s.live[keep++] = slot;
        continue;
      }
      const size_t base = k * static_cast<size_t>(cap);
      out[s.slot_ray[k]] = field::finish_ray(c, s.sigma.data() + base, s.rgb.data() + 3 * base, s.t_start.data() + base,
                                             s.t_end.data() + base, model.background, opt.field.transmittance_min,
                                             s.weights.data() + base);
      s.freed.push_back(slot);
    }
    s.live.resize(keep);
    for (int slot : s.freed)
      if (next < s.queue.size()) admit(opt, model.march_step_table.get(), s, s.queue[next++], slot);
  }
}

// The fast path over rays [0, n): rays that hit the mesh start a band in front of the hit; the
// others get their fallback outcome and, for Outcome::Front, in fallback_start where the first
// occupied sample in front of the band starts.
void render_task(const field::Model& model, const MeshHitFinder& finder, const OccupancyBoxes& boxes,
                 const HybridRenderOptions& opt, const Ray* rays, int n, field::RenderedRay* out, Outcome* outcome,
                 float* fallback_start, HybridScratch& s) {
  const field::RayMarchOptions& march = model.march;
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
        field::may_have_occupied_sample(rays[r].origin, rays[r].dir, march.t_near, t_begin, model.occupancy,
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

// Runs fn(first_ray, ray_count, scratch) on the tasks of n rays in parallel, with a per-thread
// scratch (allocated on a thread's first task and kept). Tasks write disjoint outputs.
template <typename TaskFn>
void for_each_task(const field::Model& model, int slots, std::int64_t n, const TaskFn& fn) {
  const int task = slots * kTaskTiles;
  const std::int64_t n_tasks = (n + task - 1) / task;
  parallel_for(0, n_tasks, 1, [&](std::int64_t t) {
    thread_local HybridScratch scratch;
    if (scratch.max_per_ray != model.march.max_samples_per_ray || scratch.slots() != slots ||
        static_cast<int>(scratch.t_hit.size()) < task)
      scratch.reserve(slots, model.march.max_samples_per_ray, task);
    const std::int64_t first = t * task;
    fn(first, static_cast<int>(std::min<std::int64_t>(task, n - first)), scratch);
  });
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

HybridRenderer::HybridRenderer(const field::Model& model, const TriangleMesh& mesh_world,
                               const HybridRenderOptions& options)
    : HybridRenderer(model, make_work_scene(model, mesh_world, "hybrid renderer"), options) {}

HybridRenderer::HybridRenderer(const field::Model& model, std::shared_ptr<const EmbreeScene> scene_work,
                               const HybridRenderOptions& options)
    : model_(&model), options_(options) {
  options_.check();
  ADF_CHECK(scene_work != nullptr, "hybrid renderer without a scene");
  hits_ = std::make_unique<MeshHitFinder>(std::move(scene_work));
  boxes_ = std::make_unique<OccupancyBoxes>(model.occupancy);
}

HybridRenderer::~HybridRenderer() = default;
HybridRenderer::HybridRenderer(HybridRenderer&&) noexcept = default;

void HybridRenderer::render_rays(const std::vector<Ray>& rays, std::vector<field::RenderedRay>& out,
                                 HybridStats* stats) const {
  render_rays(rays, options_, out, stats);
}

void HybridRenderer::render_rays(const std::vector<Ray>& rays, const HybridRenderOptions& options,
                                 std::vector<field::RenderedRay>& out, HybridStats* stats) const {
  const field::Model& model = *model_;
  out.assign(rays.size(), field::RenderedRay{});
  std::vector<Outcome> outcome(rays.size(), Outcome::Mesh);
  std::vector<float> fallback_start(rays.size(), model.march.t_near);
  const std::int64_t n = static_cast<std::int64_t>(rays.size());
  const int slots = options.field.tile_rays;
  for_each_task(model, slots, n, [&](std::int64_t b, int k, HybridScratch& scratch) {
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
      case Outcome::Band: ++st.fallback_band; fallback_start[i] = model.march.t_near; break;
      case Outcome::Front: ++st.fallback_front; break;
    }
    fallback.push_back(i);
  }
  if (!fallback.empty()) {
    std::vector<Outcome> unused(rays.size());
    const auto n_fallback = static_cast<std::int64_t>(fallback.size());
    for_each_task(model, slots, n_fallback, [&](std::int64_t b, int k, HybridScratch& scratch) {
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
  const RayGenerator gen(camera, cam_from_world, model_->work_from_world);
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
