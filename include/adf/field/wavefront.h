#pragma once
// The wavefront loop of every renderer of the field (field_renderer.h, the hybrid renderer): rays
// stream through a pool of ray slots, each slot owning max_per_ray sample slots. Each round,
// every live slot marches its next samples (march_ray_segment), the network evaluates all of
// them in one batch (SampleBatch), and a slot whose ray finished takes the next queued ray, so
// rounds stay full until the queue runs dry. A ray's samples do not depend on the batching: its
// march resumes exactly where it stopped, so results do not depend on the pool size, the round
// sizes or the thread count.
//
// What differs between renderers is a small ray policy (RayPolicy below): where a ray's march
// starts, on which lattice a round marches, and whether a ray is dropped after a round (the
// hybrid renderer's band check, whose rays are then marched again by its fallback).
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "adf/core/parallel.h"
#include "adf/core/rays.h"
#include "adf/field/field_renderer.h"
#include "adf/field/ray_marcher.h"
#include "adf/field/render_model.h"
#include "adf/field/round_size.h"

namespace adf::field {

// Per ray slot, kept by SampleBatch::evaluate: the transmittance so far, the weight left black
// by deferred colour, and the optical depth of the ray's latest sample (round_size.h).
struct RayShade {
  float transmittance = 1.0f;
  float black_weight = 0.0f;
  float last_optical_depth = 0.0f;
};

// One wavefront round's samples across the live ray slots: add() queues sample `slot` of ray
// slot `ray` (position in the working frame, samples of one ray added in increasing order);
// evaluate() runs the density network on all of them in one batch, scatters density into the
// per-slot sample arrays (index ray * slots_per_ray + slot), multiplies each ray's
// transmittance by exp(-sigma dt) of its new samples (fast_exp.h), and runs the colour network
// only on the samples that need it: not those behind early termination (transmittance before
// them below transmittance_min / 2) nor, while the ray's budget lasts, those of tiny weight
// (FieldRenderOptions::color_weight_budget); their colour slots get black. Without `color` the
// colour network is not run and the colour slots are left as they are. Buffers are reused
// across rounds.
struct SampleBatch {
  std::vector<Eigen::Vector3f> pos, dir, rgb;
  std::vector<float> sigma, features, optical_depth, opacity, survive;
  std::vector<int> ray, slot, color_sample;

  void clear();
  void add(const float* position_work, const Eigen::Vector3f& direction, int ray_index, int slot_index);
  void evaluate(const RenderModel& model, const FieldRenderOptions& options, int slots_per_ray,
                const float* t_start, const float* t_end, float* sigma_out, float* rgb_out, RayShade* shade,
                bool color = true);
};

// A finished ray's outputs from its n samples (sigma, rgb, intervals [t_start, t_end)): the
// composite up to early termination at transmittance_min, the expected depth, the midpoint and
// the 0.1 / 0.9 weight quantiles. weights: n floats of scratch (the samples' weights on return).
RenderedRay finish_ray(int n, const float* sigma, const float* rgb, const float* t_start, const float* t_end,
                       const Eigen::Vector3f& background, float transmittance_min, float* weights);

// The pool of ray slots (per thread, reused: no allocation per ray or round).
struct WavefrontSlots {
  int max_per_ray = 0;
  std::vector<float> t_start, t_end, pos, sigma, rgb, weights;  // slot * max_per_ray + sample
  std::vector<int> item;   // per slot: the queue item (policy's index) it marches
  std::vector<int> count;  // per slot: samples so far
  std::vector<int> limit;  // per slot: samples at most (policy's max_samples, the capacity)
  std::vector<int> round, last;  // per slot: next round's samples, last round's
  std::vector<RayMarchCursor> cursor;
  std::vector<RayShade> shade;
  std::vector<float> transmittance_before;
  std::vector<int> live, freed;  // slots marching, slots whose ray finished this round
  SampleBatch batch;

  void reserve(int slots, int max_samples);
  int slots() const { return static_cast<int>(count.size()); }
};

// A finished ray's samples, handed to the policy (finish_ray turns them into a RenderedRay).
struct MarchedRay {
  int n = 0;
  const float* sigma = nullptr;
  const float* rgb = nullptr;  // black where deferred colour skipped a sample; unset without colour
  const float* t_start = nullptr;
  const float* t_end = nullptr;
  float* weights = nullptr;  // n floats of scratch
  bool exhausted = false;    // the march reached its t_far or its sample limit

  RenderedRay finish(const Eigen::Vector3f& background, float transmittance_min) const {
    return finish_ray(n, sigma, rgb, t_start, t_end, background, transmittance_min, weights);
  }
};

// What run_wavefront asks of a ray policy (queue items 0 .. n_items-1):
//   static constexpr bool kColor;                // false: the density network only
//   const Ray& ray(int item) const;
//   float t_far(int item) const;                 // where the march ends
//   int max_samples(int item) const;             // samples at most (the slot's capacity caps it)
//   RayMarchCursor start(int item) const;        // where the march starts, its step table
//   int first_round() const, min_round() const, max_round() const;  // samples a round, round_size.h
//   const SampleSpacing& spacing(int item, const RayMarchCursor&, const RayShade&) const;
//   bool drop(int item, const RayMarchCursor&, bool exhausted, float transmittance);  // after a round
//   void finish(int item, const MarchedRay&);    // the ray terminated or is exhausted
// A ray is marched until its transmittance is below options.transmittance_min or it is
// exhausted (its cursor is done or it has max_samples samples); a dropped ray gets no finish().
template <typename Policy>
void run_wavefront(const RenderModel& model, const FieldRenderOptions& options, int n_items, Policy& policy,
                   WavefrontSlots& s) {
  const int cap = s.max_per_ray;
  const auto capacity = static_cast<std::size_t>(cap);
  int next = 0;
  const auto admit = [&](int slot) {
    const auto k = static_cast<std::size_t>(slot);
    s.item[k] = next;
    s.count[k] = 0;
    s.limit[k] = std::min(cap, policy.max_samples(next));
    s.cursor[k] = policy.start(next);
    s.shade[k] = RayShade{};
    s.round[k] = policy.first_round();
    s.live.push_back(slot);
    ++next;
  };
  s.live.clear();
  for (int slot = 0; slot < s.slots() && next < n_items; ++slot) admit(slot);
  while (!s.live.empty()) {
    s.batch.clear();
    for (int slot : s.live) {
      const auto k = static_cast<std::size_t>(slot);
      const int item = s.item[k];
      const Ray& ray = policy.ray(item);
      const std::size_t base = k * capacity;
      int& c = s.count[k];
      const int room = std::min({s.round[k], policy.max_round(), s.limit[k] - c});
      s.transmittance_before[k] = s.shade[k].transmittance;
      const SampleSpan span{s.t_start.data() + base + c, s.t_end.data() + base + c,
                            s.pos.data() + 3 * (base + static_cast<std::size_t>(c)), room};
      const int n_new =
          room > 0 ? march_ray_segment(ray.origin, ray.dir, policy.t_far(item), 0.0f, &model.occupancy(),
                                       policy.spacing(item, s.cursor[k], s.shade[k]), room, s.cursor[k], span)
                   : 0;
      for (int i = 0; i < n_new; ++i)
        s.batch.add(s.pos.data() + 3 * (base + static_cast<std::size_t>(c + i)), ray.dir, slot, c + i);
      c += n_new;
      s.last[k] = n_new;
    }
    s.batch.evaluate(model, options, cap, s.t_start.data(), s.t_end.data(), s.sigma.data(), s.rgb.data(),
                     s.shade.data(), Policy::kColor);
    std::size_t keep = 0;
    s.freed.clear();
    for (int slot : s.live) {
      const auto k = static_cast<std::size_t>(slot);
      const RayMarchCursor& cur = s.cursor[k];
      const int c = s.count[k];
      const float transmittance = s.shade[k].transmittance;
      const bool exhausted = cur.done || c >= s.limit[k];
      if (policy.drop(s.item[k], cur, exhausted, transmittance)) {
        s.freed.push_back(slot);
        continue;
      }
      if (transmittance >= options.transmittance_min && !exhausted) {
        s.round[k] = next_round_samples_from_last(s.transmittance_before[k], transmittance, s.last[k],
                                                  s.shade[k].last_optical_depth, options.transmittance_min,
                                                  policy.min_round(), policy.max_round());
        s.live[keep++] = slot;
        continue;
      }
      const std::size_t base = k * capacity;
      policy.finish(s.item[k], MarchedRay{c, s.sigma.data() + base, s.rgb.data() + 3 * base, s.t_start.data() + base,
                                          s.t_end.data() + base, s.weights.data() + base, exhausted});
      s.freed.push_back(slot);
    }
    s.live.resize(keep);
    for (int slot : s.freed)
      if (next < n_items) admit(slot);
  }
}

// Rays per parallel task of a renderer: a task streams its rays through one pool of slots.
inline constexpr int kTaskPools = 16;  // a task is this many pools' worth of rays

// Runs fn(first_ray, ray_count, scratch) on tasks of `task_rays` consecutive rays of n, in
// parallel, with a per-thread Scratch (allocated on a thread's first task and kept: no
// allocation per task). Scratch has `bool fits(int slots, int max_per_ray, int task_rays) const`
// and `void reserve(int slots, int max_per_ray, int task_rays)`. Tasks write disjoint outputs,
// so results do not depend on the thread count.
template <typename Scratch, typename TaskFn>
void for_each_ray_task(std::int64_t n, int slots, int max_per_ray, const TaskFn& fn) {
  slots = std::max(1, slots);
  const int task_rays = slots * kTaskPools;
  const std::int64_t n_tasks = (n + task_rays - 1) / task_rays;
  parallel_for(0, n_tasks, 1, [&](std::int64_t t) {
    thread_local Scratch scratch;
    if (!scratch.fits(slots, max_per_ray, task_rays)) scratch.reserve(slots, max_per_ray, task_rays);
    const std::int64_t first = t * task_rays;
    fn(first, static_cast<int>(std::min<std::int64_t>(task_rays, n - first)), scratch);
  });
}

}  // namespace adf::field
