#include "adf/geometry/hybrid_occlusion.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <span>
#include <utility>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/ray_marcher.h"
#include "adf/field/wavefront.h"
#include "adf/field/volume_render.h"
#include "adf/geometry/embree_scene.h"
#include "adf/geometry/model_mesh.h"

namespace adf {
namespace {

constexpr const char* kOptionsName = "hybrid occlusion options";

// One AO query in the working frame, built identically by the reference and the fast path.
struct Query {
  Eigen::Vector3f dir = Eigen::Vector3f::UnitZ();
  float t_far = 0.0f;
  bool valid = false;  // false: no point (AO 1)
};

Query make_query(const field::RenderModel& model, const Eigen::Vector3d& origin_work,
                 const Eigen::Vector3d& point_world, double margin_frac) {
  Query q;
  if (!point_world.allFinite()) return q;
  const Eigen::Vector3d to_point = model.work_from_world() * point_world - origin_work;
  const double dist = to_point.norm();
  if (!(dist > 0.0)) return q;
  q.dir = (to_point / dist).cast<float>();
  q.t_far = static_cast<float>(dist * (1.0 - margin_frac));
  q.valid = true;
  return q;
}

// One query's march on the fast path: the forward item (samples from b0 on) first, then, when
// those never got opaque, the prefix item (samples [0, b0)).
struct QueryState {
  Ray ray;                       // from camera j's centre towards the point (working frame)
  float t_far = 0.0f;
  field::RayMarchCursor forward;  // where the forward samples start (sample b0)
  int b0 = 0;                    // samples in front of the forward ones
  float t_fwd = 1.0f;            // transmittance of the forward samples
};

// Per-thread storage of one task: the pool of ray slots (wavefront.h) and the task's queries.
struct Scratch {
  field::WavefrontSlots slots;
  std::vector<QueryState> state;
  std::vector<MeshRay> mesh_rays;
  std::vector<Hit> hits;
  std::vector<int> mesh_owner;
  std::vector<int> forward, prefix;  // the queries of each pass

  bool fits(int n_slots, int max_per_ray, int task_rays) const {
    return slots.slots() == n_slots && slots.max_per_ray == max_per_ray && static_cast<int>(state.size()) >= task_rays;
  }
  void reserve(int n_slots, int max_per_ray, int task_rays) {
    slots.reserve(n_slots, max_per_ray);
    state.resize(static_cast<size_t>(task_rays));
  }
};

// Transmittance of a march's samples, taken `chunk` samples at a time as its rounds did: the
// product of each chunk's exp(-sum sigma_i dt_i).
float samples_transmittance(const field::MarchedRay& samples, int chunk) {
  float transmittance = 1.0f;
  for (int first = 0; first < samples.n; first += chunk) {
    float optical = 0.0f;
    for (int i = first; i < std::min(samples.n, first + chunk); ++i)
      optical += samples.sigma[i] * (samples.t_end[i] - samples.t_start[i]);
    transmittance *= std::exp(-optical);
  }
  return transmittance;
}

// The ray policy (wavefront.h) of one AO pass: density only, the reference's lattice (march's
// spacing, jitter 0). The forward pass starts each query at its sample b0 and marches rounds of
// segment_samples, stopping early once T_fwd < transmittance_min; the prefix pass marches
// samples [0, b0) from t_near in one round.
class OcclusionPolicy {
 public:
  static constexpr bool kColor = false;
  OcclusionPolicy(const field::RenderModel& model, const HybridOcclusionOptions& opt,
                  std::vector<QueryState>& state, const std::vector<int>& queries, bool prefix,
                  const std::function<void(int, const field::MarchedRay&)>& done)
      : model_(model), opt_(opt), state_(state), queries_(queries), prefix_(prefix), done_(done) {}

  const Ray& ray(int item) const { return query(item).ray; }
  float t_far(int item) const { return query(item).t_far; }
  int max_samples(int item) const {
    const QueryState& q = query(item);
    return prefix_ ? q.b0 : model_.march().max_samples_per_ray - q.b0;
  }
  field::RayMarchCursor start(int item) const {
    return prefix_ ? field::RayMarchCursor{model_.march().t_near, false, false, model_.step_table()}
                   : query(item).forward;
  }
  int first_round() const { return round(); }
  int min_round() const { return round(); }
  int max_round() const { return round(); }
  int round() const { return prefix_ ? model_.march().max_samples_per_ray : opt_.segment_samples; }
  const field::SampleSpacing& spacing(int, const field::RayMarchCursor&, const field::RayShade&) const {
    return model_.march().spacing;
  }
  bool drop(int, const field::RayMarchCursor&, bool, float) const { return false; }
  void finish(int item, const field::MarchedRay& samples) const { done_(queries_[static_cast<size_t>(item)], samples); }

 private:
  const QueryState& query(int item) const { return state_[static_cast<size_t>(queries_[static_cast<size_t>(item)])]; }

  const field::RenderModel& model_;
  const HybridOcclusionOptions& opt_;
  std::vector<QueryState>& state_;
  const std::vector<int>& queries_;
  bool prefix_;
  const std::function<void(int, const field::MarchedRay&)>& done_;
};

// Where the forward samples of a ray start: the cursor before its first sample whose interval
// starts at or after t_begin (on the reference's lattice from t_near), and how many samples lie
// in front of it. The samples in front are marched for their positions only.
void seek_forward(const field::RenderModel& model, QueryState& q, float t_begin) {
  field::RayMarchCursor cursor{model.march().t_near, false, false, model.step_table()};
  q.b0 = 0;
  float t_start = 0.0f, t_stop = 0.0f, x[3];
  while (q.b0 < model.march().max_samples_per_ray) {
    const field::RayMarchCursor before = cursor;
    if (field::march_ray_segment(q.ray.origin, q.ray.dir, q.t_far, 0.0f, &model.occupancy(),
                                 model.march().spacing, 1, cursor,
                                 field::SampleSpan{&t_start, &t_stop, x, 1}) == 0)
      break;  // no sample from t_begin on: the forward march is empty (cursor done)
    if (t_start >= t_begin) {
      cursor = before;
      break;
    }
    ++q.b0;
  }
  q.forward = cursor;
}

}  // namespace

void HybridOcclusionOptions::check() const {
  if (!(band >= 0.0f) || !std::isfinite(band))
    throw_input_error(kOptionsName, "band", "expected a finite distance >= 0 (working units)");
  if (!(transmittance_min > 0.0f && transmittance_min < 1.0f))
    throw_input_error(kOptionsName, "transmittance_min", "expected a value in (0, 1)");
  if (segment_samples < 1) throw_input_error(kOptionsName, "segment_samples", "expected >= 1");
  if (chunk_rays < 1) throw_input_error(kOptionsName, "chunk_rays", "expected >= 1");
}

std::vector<float> field_occlusion_ao(const field::RenderModel& model, const Rigid3d& cam_from_world_j,
                                      const std::vector<Eigen::Vector3d>& points_world, double margin_frac) {
  std::vector<float> ao(points_world.size(), 1.0f);
  const Eigen::Vector3d origin_d = model.work_from_world() * camera_center(cam_from_world_j);
  const Eigen::Vector3f origin = origin_d.cast<float>();
  const std::int64_t n = static_cast<std::int64_t>(points_world.size());
  const std::int64_t chunk = 256;
  parallel_for(0, (n + chunk - 1) / chunk, 1, [&](std::int64_t c) {
    const std::int64_t begin = c * chunk, end = std::min(n, begin + chunk);
    const int cap = model.march().max_samples_per_ray;
    std::vector<float> t_start, t_end, pos, sigma;
    std::vector<std::int64_t> offset{0};
    std::vector<std::int64_t> owners;
    for (std::int64_t p = begin; p < end; ++p) {
      const Query q = make_query(model, origin_d, points_world[static_cast<size_t>(p)], margin_frac);
      if (!q.valid) continue;
      const std::int64_t base = offset.back();
      const size_t room = static_cast<size_t>(base + cap);
      t_start.resize(room), t_end.resize(room), pos.resize(room * 3);
      int k = 0;
      if (q.t_far > model.march().t_near)
        k = field::march_ray(origin, q.dir, model.march().t_near, q.t_far, 0.0f, &model.occupancy(),
                             model.march(),
                             {t_start.data() + base, t_end.data() + base, pos.data() + base * 3, cap});
      offset.push_back(base + k);
      owners.push_back(p);
    }
    const std::int64_t total = offset.back();
    sigma.resize(static_cast<size_t>(total));
    if (total > 0) model.density_work(pos.data(), static_cast<int>(total), sigma.data());
    for (size_t r = 0; r < owners.size(); ++r) {
      const std::int64_t b = offset[r], cnt = offset[r + 1] - offset[r];
      const float t = cnt > 0 ? field::ray_transmittance<float>(static_cast<int>(cnt), sigma.data() + b,
                                                                 t_start.data() + b, t_end.data() + b)
                              : 1.0f;
      ao[static_cast<size_t>(owners[r])] = 1.0f - t;
    }
  });
  return ao;
}

HybridOcclusion::HybridOcclusion(const field::RenderModel& model, const TriangleMesh& mesh_world,
                                 const HybridOcclusionOptions& options)
    : HybridOcclusion(model, make_work_scene(model, mesh_world, "hybrid occlusion"), options) {}

HybridOcclusion::HybridOcclusion(const field::RenderModel& model,
                                 std::shared_ptr<const EmbreeScene> scene_work,
                                 const HybridOcclusionOptions& options)
    : model_(&model), options_(options), scene_(std::move(scene_work)) {
  options_.check();
  ADF_CHECK(scene_ != nullptr, "hybrid occlusion without a scene");
}

HybridOcclusion::~HybridOcclusion() = default;
HybridOcclusion::HybridOcclusion(HybridOcclusion&&) noexcept = default;

std::vector<float> HybridOcclusion::occlusion_ao(const Rigid3d& cam_from_world_j,
                                                 const std::vector<Eigen::Vector3d>& points_world,
                                                 double margin_frac, HybridOcclusionStats* stats) const {
  const field::RenderModel& model = *model_;
  const HybridOcclusionOptions& opt = options_;
  std::vector<float> ao(points_world.size(), 1.0f);
  const Eigen::Vector3d origin_d = model.work_from_world() * camera_center(cam_from_world_j);
  const Eigen::Vector3f origin = origin_d.cast<float>();
  const float t_near = model.march().t_near;
  field::FieldRenderOptions engine;
  engine.transmittance_min = opt.transmittance_min;
  const std::int64_t n = static_cast<std::int64_t>(points_world.size());
  std::atomic<std::int64_t> n_queries{0}, n_empty{0}, n_prefix_skipped{0}, n_early{0}, n_full{0}, n_samples{0};

  field::for_each_ray_task<Scratch>(n, opt.chunk_rays, model.march().max_samples_per_ray, [&](std::int64_t begin, int m,
                                                                                          Scratch& s) {
    std::int64_t queries = 0, empty = 0, prefix_skipped = 0, early = 0, full = 0, evaluated = 0;
    // Queries and their first mesh hits inside [t_near, t_far] (one batched Embree call).
    s.mesh_rays.clear(), s.mesh_owner.clear(), s.forward.clear(), s.prefix.clear();
    for (int r = 0; r < m; ++r) {
      const Query q = make_query(model, origin_d, points_world[static_cast<size_t>(begin + r)], margin_frac);
      if (!q.valid) continue;  // AO stays 1
      ++queries;
      if (!(q.t_far > t_near)) {  // no sample, as in the reference
        ao[static_cast<size_t>(begin + r)] = 0.0f;
        ++empty;
        continue;
      }
      QueryState& st = s.state[static_cast<size_t>(r)];
      st.ray = Ray{origin, q.dir, 1.0f};
      st.t_far = q.t_far;
      st.forward = field::RayMarchCursor{t_near, false, false, model.step_table()};
      st.b0 = 0;
      st.t_fwd = 1.0f;
      s.forward.push_back(r);
      s.mesh_rays.push_back(MeshRay{origin, q.dir, t_near, q.t_far}), s.mesh_owner.push_back(r);
    }
    s.hits.resize(s.mesh_rays.size());
    scene_->intersect(std::span<const MeshRay>(s.mesh_rays), std::span<Hit>(s.hits));
    // Mesh hits: the forward samples start at t_hit - band (no hit: all samples are forward).
    for (size_t h = 0; h < s.hits.size(); ++h)
      if (s.hits[h].hit()) seek_forward(model, s.state[static_cast<size_t>(s.mesh_owner[h])], s.hits[h].t - opt.band);

    // Forward pass: T_fwd < transmittance_min bounds the total transmittance (see the header),
    // so AO = 1 - T_fwd; otherwise the ray needs its prefix too, when it has one.
    const std::function<void(int, const field::MarchedRay&)> forward_done = [&](int r, const field::MarchedRay& x) {
      QueryState& st = s.state[static_cast<size_t>(r)];
      evaluated += x.n;
      st.t_fwd = samples_transmittance(x, opt.segment_samples);
      if (st.t_fwd >= opt.transmittance_min && st.b0 > 0) {
        s.prefix.push_back(r);
        return;
      }
      ao[static_cast<size_t>(begin + r)] = 1.0f - st.t_fwd;
      if (st.b0 > 0) ++prefix_skipped, ++early;
      else if (x.n == 0) ++empty;
      else if (x.exhausted) ++full;
      else ++early;
    };
    OcclusionPolicy forward(model, opt, s.state, s.forward, false, forward_done);
    field::run_wavefront(model, engine, static_cast<int>(s.forward.size()), forward, s.slots);

    // Prefix pass: AO = 1 - T_pre T_fwd over every sample (the reference itself).
    const std::function<void(int, const field::MarchedRay&)> prefix_done = [&](int r, const field::MarchedRay& x) {
      const QueryState& st = s.state[static_cast<size_t>(r)];
      evaluated += x.n;
      ao[static_cast<size_t>(begin + r)] = 1.0f - samples_transmittance(x, x.n) * st.t_fwd;
      if (x.exhausted) ++full;
      else ++early;
    };
    OcclusionPolicy prefix(model, opt, s.state, s.prefix, true, prefix_done);
    field::run_wavefront(model, engine, static_cast<int>(s.prefix.size()), prefix, s.slots);

    n_queries += queries, n_empty += empty, n_prefix_skipped += prefix_skipped, n_early += early, n_full += full;
    n_samples += evaluated;
  });
  if (stats) {
    stats->queries = n_queries, stats->empty = n_empty, stats->prefix_skipped = n_prefix_skipped;
    stats->early_stop = n_early, stats->full = n_full, stats->samples_evaluated = n_samples;
  }
  return ao;
}

}  // namespace adf
