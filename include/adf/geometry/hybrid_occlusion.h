#pragma once
// AO_occ queries (bake_pair.h): 1 - transmittance of the field along the segment from a camera
// centre towards a point, up to (1 - margin_frac) of the distance, for many points at once.
//
// Reference (field_occlusion_ao): the ray's samples are march_ray's from march.t_near to t_far
// (occupancy grid, jitter 0, at most march.max_samples_per_ray), every one is evaluated and
// AO = 1 - exp(-sum sigma_i dt_i).
//
// Fast path (HybridOcclusion) evaluates a subset of exactly those samples (same positions, the
// marcher resumed round by round in the wavefront loop of the renderers, field/wavefront.h,
// with the density network only) and is within transmittance_min of the reference:
//  - no occupied sample in the interval: AO = 0 with no network call (the reference has no
//    sample either, so this is exact);
//  - the mesh is hit at t_hit inside the interval: the samples from t_hit - band on (the
//    "forward" samples) are evaluated first, front to back, a segment at a time. Once their
//    transmittance T_fwd < transmittance_min the ray stops: with T_pre the transmittance of the
//    skipped prefix (<= 1) and T_post that of the rest (<= 1) the reference is
//    AO_ref = 1 - T_pre T_fwd T_post in [1 - T_fwd, 1], so AO = 1 - T_fwd is within T_fwd.
//    When the forward samples never get that opaque (the mesh disagrees with the field, a hole,
//    the surface is past the end), the prefix is evaluated too, in a second pass, and
//    AO = 1 - T_pre T_fwd over all samples: the reference itself;
//  - no mesh hit: the forward samples are all samples (prefix empty), front to back with the
//    same early termination.
// The mesh therefore only decides which samples are looked at first; it can make a query
// cheaper (haze or floaters in front of an occluder are never evaluated) but never changes the
// answer by more than transmittance_min: the fast path is never silently wrong. Differences
// beyond that are float rounding (sums taken in another order).
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "adf/core/pose.h"
#include "adf/field/render_model.h"
#include "adf/geometry/triangle_mesh.h"

namespace adf {

class EmbreeScene;

struct HybridOcclusionOptions {
  // Working units in front of the mesh hit where the forward samples begin: ~two occupancy
  // cells of the default 128^3 grid (1/32 working units each), as HybridRenderOptions::band.
  float band = 0.07f;
  float transmittance_min = 1e-4f;  // early termination; the bound on |AO - AO_ref|, in (0, 1)
  int segment_samples = 32;         // samples per ray per wavefront round, >= 1
  // Ray slots of a wavefront pool (field/wavefront.h: queries marched at once; a parallel task
  // streams field::kTaskPools pools' worth of queries through it), >= 1.
  int chunk_rays = 64;

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

struct HybridOcclusionStats {
  std::int64_t queries = 0;        // points with a finite position
  std::int64_t empty = 0;          // no occupied sample: AO 0, no network call
  std::int64_t prefix_skipped = 0; // stopped on T_fwd with a non-empty prefix never evaluated
  std::int64_t early_stop = 0;     // stopped on the transmittance before the end (any path)
  std::int64_t full = 0;           // every sample evaluated (the reference computation)
  std::int64_t samples_evaluated = 0;
};

// The reference. points_world: input world frame, NaN entries (no point) get AO 1.
std::vector<float> field_occlusion_ao(const field::RenderModel& model, const Rigid3d& cam_from_world_j,
                                      const std::vector<Eigen::Vector3d>& points_world, double margin_frac);

class HybridOcclusion {
 public:
  // mesh_world: input world frame (as adf extract writes it), mapped with model.work_from_world().
  // Keeps a reference to `model`, which must outlive this object. Throws InputError when the
  // mesh has no triangles.
  HybridOcclusion(const field::RenderModel& model, const TriangleMesh& mesh_world,
                  const HybridOcclusionOptions& options = {});
  // The same with the mesh already in the working frame as a scene (model_mesh.h's make_work_scene).
  HybridOcclusion(const field::RenderModel& model, std::shared_ptr<const EmbreeScene> scene_work,
                  const HybridOcclusionOptions& options = {});
  // Not from a temporary model (the reference would dangle).
  HybridOcclusion(const field::RenderModel&&, const TriangleMesh&,
                  const HybridOcclusionOptions& = {}) = delete;
  HybridOcclusion(const field::RenderModel&&, std::shared_ptr<const EmbreeScene>,
                  const HybridOcclusionOptions& = {}) = delete;
  ~HybridOcclusion();
  HybridOcclusion(HybridOcclusion&&) noexcept;
  HybridOcclusion(const HybridOcclusion&) = delete;
  HybridOcclusion& operator=(const HybridOcclusion&) = delete;

  // Same contract as field_occlusion_ao; thread-parallel, deterministic.
  std::vector<float> occlusion_ao(const Rigid3d& cam_from_world_j, const std::vector<Eigen::Vector3d>& points_world,
                                  double margin_frac, HybridOcclusionStats* stats = nullptr) const;

  const HybridOcclusionOptions& options() const { return options_; }

 private:
  const field::RenderModel* model_;  // not owned
  HybridOcclusionOptions options_;
  std::shared_ptr<const EmbreeScene> scene_;  // working frame
};

}  // namespace adf
