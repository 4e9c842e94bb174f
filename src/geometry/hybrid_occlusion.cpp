#include "adf/geometry/hybrid_occlusion.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <span>
#include <utility>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/ray_marcher.h"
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

Query make_query(const field::Model& model, const Eigen::Vector3d& origin_work, const Eigen::Vector3d& point_world,
                 double margin_frac) {
  Query q;
  if (!point_world.allFinite()) return q;
  const Eigen::Vector3d to_point = model.work_from_world * point_world - origin_work;
  const double dist = to_point.norm();
  if (!(dist > 0.0)) return q;
  q.dir = (to_point / dist).cast<float>();
  q.t_far = static_cast<float>(dist * (1.0 - margin_frac));
  q.valid = true;
  return q;
}

// Per-ray progress of the fast path; samples [0, b0) are the prefix, [b0, count) forward.
struct RayState {
  field::RayMarchCursor cursor;
  int count = 0, b0 = 0, next = 0;
  float t_fwd = 1.0f, t_pre = 1.0f;
  bool prefix_done = false, finished = true;
};

// Per-thread storage of one chunk; every ray owns `cap` sample slots.
struct Scratch {
  int cap = 0, rays = 0;
  std::vector<float> t_start, t_end, pos, sigma;
  std::vector<RayState> state;
  std::vector<Query> queries;
  std::vector<MeshRay> mesh_rays;
  std::vector<Hit> hits;
  std::vector<int> mesh_owner;
  std::vector<float> batch_pos, batch_sigma;
  struct Range {
    int ray, begin, end;
    bool prefix;
  };
  std::vector<Range> ranges;

  void reserve(int chunk, int max_samples) {
    cap = max_samples, rays = chunk;
    const size_t n = static_cast<size_t>(chunk) * static_cast<size_t>(max_samples);
    t_start.resize(n), t_end.resize(n), pos.resize(3 * n), sigma.resize(n);
    state.resize(static_cast<size_t>(chunk));
  }
};

}  // namespace

void HybridOcclusionOptions::check() const {
  if (!(band >= 0.0f) || !std::isfinite(band))
    throw_input_error(kOptionsName, "band", "expected a finite distance >= 0 (working units)");
  if (!(transmittance_min > 0.0f && transmittance_min < 1.0f))
    throw_input_error(kOptionsName, "transmittance_min", "expected a value in (0, 1)");
  if (segment_samples < 1) throw_input_error(kOptionsName, "segment_samples", "expected >= 1");
  if (chunk_rays < 1) throw_input_error(kOptionsName, "chunk_rays", "expected >= 1");
}

std::vector<float> field_occlusion_ao(const field::Model& model, const Rigid3d& cam_from_world_j,
                                      const std::vector<Eigen::Vector3d>& points_world, double margin_frac) {
  std::vector<float> ao(points_world.size(), 1.0f);
  const Eigen::Vector3d origin_d = model.work_from_world * camera_center(cam_from_world_j);
  const Eigen::Vector3f origin = origin_d.cast<float>();
  const std::int64_t n = static_cast<std::int64_t>(points_world.size());
  const std::int64_t chunk = 256;
  parallel_for(0, (n + chunk - 1) / chunk, 1, [&](std::int64_t c) {
    const std::int64_t begin = c * chunk, end = std::min(n, begin + chunk);
    const int cap = model.march.max_samples_per_ray;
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
      if (q.t_far > model.march.t_near)
        k = field::march_ray(origin, q.dir, model.march.t_near, q.t_far, 0.0f, &model.occupancy, model.march,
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

HybridOcclusion::HybridOcclusion(const field::Model& model, const TriangleMesh& mesh_world,
                                 const HybridOcclusionOptions& options)
    : HybridOcclusion(model, make_work_scene(model, mesh_world, "hybrid occlusion"), options) {}

HybridOcclusion::HybridOcclusion(const field::Model& model, std::shared_ptr<const EmbreeScene> scene_work,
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
  const field::Model& model = *model_;
  const HybridOcclusionOptions& opt = options_;
  std::vector<float> ao(points_world.size(), 1.0f);
  const Eigen::Vector3d origin_d = model.work_from_world * camera_center(cam_from_world_j);
  const Eigen::Vector3f origin = origin_d.cast<float>();
  const float t_near = model.march.t_near;
  const std::int64_t n = static_cast<std::int64_t>(points_world.size());
  const int chunk = opt.chunk_rays;
  std::atomic<std::int64_t> n_queries{0}, n_empty{0}, n_prefix_skipped{0}, n_early{0}, n_full{0}, n_samples{0};

  parallel_for(0, (n + chunk - 1) / chunk, 1, [&](std::int64_t c) {
    thread_local Scratch s;
    if (s.cap != model.march.max_samples_per_ray || s.rays < chunk) s.reserve(chunk, model.march.max_samples_per_ray);
    const int cap = s.cap;
    const std::int64_t begin = c * chunk;
    const int m = static_cast<int>(std::min<std::int64_t>(chunk, n - begin));
    std::int64_t queries = 0, empty = 0, prefix_skipped = 0, early = 0, full = 0, evaluated = 0;

    // Queries and their first mesh hits inside [t_near, t_far] (one batched Embree call).
    s.queries.resize(static_cast<size_t>(m));
    s.mesh_rays.clear(), s.mesh_owner.clear();
    for (int r = 0; r < m; ++r) {
      const Query q = make_query(model, origin_d, points_world[static_cast<size_t>(begin + r)], margin_frac);
      s.queries[static_cast<size_t>(r)] = q;
      RayState& st = s.state[static_cast<size_t>(r)];
      st = RayState{};
      if (!q.valid) continue;  // AO stays 1
      ++queries;
      st.finished = false;
      st.cursor = field::RayMarchCursor{t_near, false, false, model.march_step_table.get()};
      if (!(q.t_far > t_near)) st.cursor.done = true;  // no sample, as in the reference
      else s.mesh_rays.push_back(MeshRay{origin, q.dir, t_near, q.t_far}), s.mesh_owner.push_back(r);
    }
    s.hits.resize(s.mesh_rays.size());
    scene_->intersect(std::span<const MeshRay>(s.mesh_rays), std::span<Hit>(s.hits));

    auto march = [&](int r, int room) {
      RayState& st = s.state[static_cast<size_t>(r)];
      const size_t base = static_cast<size_t>(r) * static_cast<size_t>(cap) + static_cast<size_t>(st.count);
      room = std::min(room, cap - st.count);
      if (room <= 0 || st.cursor.done) return 0;
      const int k = field::march_ray_segment(origin, s.queries[static_cast<size_t>(r)].dir,
                                             s.queries[static_cast<size_t>(r)].t_far, 0.0f, &model.occupancy,
                                             model.march.spacing, room, st.cursor,
                                             {s.t_start.data() + base, s.t_end.data() + base, s.pos.data() + 3 * base, room});
      st.count += k;  // fewer than `room` only when the march reached t_far (cursor.done)
      return k;
    };
    // Mesh hits: march (positions only) past t_hit - band; the forward samples start there.
    for (size_t h = 0; h < s.hits.size(); ++h) {
      if (!s.hits[h].hit()) continue;
      const int r = s.mesh_owner[h];
      RayState& st = s.state[static_cast<size_t>(r)];
      const float t_begin = s.hits[h].t - opt.band;
      const float* ts = s.t_start.data() + static_cast<size_t>(r) * static_cast<size_t>(cap);
      while (!st.cursor.done && st.count < cap && (st.count == 0 || ts[st.count - 1] < t_begin))
        march(r, opt.segment_samples);
      int b0 = st.count;
      while (b0 > 0 && ts[b0 - 1] >= t_begin) --b0;
      st.b0 = st.next = b0;
    }

    // Wavefront rounds: each live ray adds its next forward segment (or its prefix) to one batch.
    auto at_end = [&](const RayState& st) { return st.next == st.count && (st.cursor.done || st.count >= cap); };
    auto finish = [&](int r, RayState& st, float transmittance) {
      ao[static_cast<size_t>(begin + r)] = 1.0f - transmittance;
      st.finished = true;
      if (st.count == 0) ++empty;
      else if (st.prefix_done || st.b0 == 0) {
        if (at_end(st)) ++full;
        else ++early;
      } else {
        ++prefix_skipped, ++early;
      }
    };
    for (;;) {
      s.ranges.clear();
      for (int r = 0; r < m; ++r) {
        RayState& st = s.state[static_cast<size_t>(r)];
        if (st.finished) continue;
        while (st.count - st.next < opt.segment_samples && !st.cursor.done && st.count < cap)
          march(r, opt.segment_samples - (st.count - st.next));
        if (st.next < st.count) {
          s.ranges.push_back({r, st.next, std::min(st.count, st.next + opt.segment_samples), false});
        } else if (st.b0 > 0 && !st.prefix_done) {
          s.ranges.push_back({r, 0, st.b0, true});  // the forward samples never became opaque
        } else {
          finish(r, st, st.t_pre * st.t_fwd);
        }
      }
      if (s.ranges.empty()) break;
      s.batch_pos.clear();
      for (const Scratch::Range& g : s.ranges) {
        const float* p = s.pos.data() + 3 * (static_cast<size_t>(g.ray) * static_cast<size_t>(cap));
        s.batch_pos.insert(s.batch_pos.end(), p + 3 * g.begin, p + 3 * g.end);
      }
      const int nb = static_cast<int>(s.batch_pos.size() / 3);
      s.batch_sigma.resize(static_cast<size_t>(nb));
      model.density_work(s.batch_pos.data(), nb, s.batch_sigma.data());
      evaluated += nb;
      size_t k = 0;
      for (const Scratch::Range& g : s.ranges) {
        RayState& st = s.state[static_cast<size_t>(g.ray)];
        const size_t base = static_cast<size_t>(g.ray) * static_cast<size_t>(cap);
        float optical = 0.0f;
        for (int i = g.begin; i < g.end; ++i, ++k)
          optical += s.batch_sigma[k] * (s.t_end[base + static_cast<size_t>(i)] - s.t_start[base + static_cast<size_t>(i)]);
        if (g.prefix) {
          st.t_pre = std::exp(-optical);
          st.prefix_done = true;
        } else {
          st.t_fwd *= std::exp(-optical);
          st.next = g.end;
        }
        // T_fwd alone bounds the total transmittance (see the header), so either test may stop.
        const float total = st.t_pre * st.t_fwd;
        if (st.t_fwd < opt.transmittance_min) finish(g.ray, st, st.prefix_done ? total : st.t_fwd);
        else if (total < opt.transmittance_min) finish(g.ray, st, total);
      }
    }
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
