#pragma once
// Mesh-guided rendering of a trained field: the same per-ray outputs as field_renderer.h (the
// reference), with the empty space in front of the surface skipped by an Embree ray cast.
//
// Per ray (working frame):
//  1. t_hit = the first hit on the render mesh (model_mesh.h's read_render_mesh: the extracted
//     surface plus the background mesh beyond the unit box) in [march.t_near, march.t_far];
//  2. the field is marched (occupancy grid, march_ray_segment) from max(t_near, t_hit - band')
//     on, and beyond the band for as long as the transmittance is >= transmittance_min (the
//     tail below tail_transmittance on a coarser lattice, see the option). band' = band *
//     max(1, |x_hit|_inf)^2: the background mesh's lattice cells stretch like the contraction;
//  3. fallback to occupancy-grid marching from t_near (field::render_rays' lattice, with the
//     same tail treatment) when
//     - the mesh is missed (background the background mesh lacks, holes in the mesh), or
//     - the field's transmittance at t_hit + band' is still above 1 - min_band_opacity (the mesh
//       disagrees with the field: a surface the field does not make opaque, thin structures), or
//     - check_front is set and an occupied occupancy cell lies in [t_near, t_hit - band']
//       (a floater or a thin structure the mesh missed could be there). Checked by conservative
//       filters first (an Embree cast against the occupied blocks, occupancy_boxes.h; then the
//       grid's DDA), the exact march only for the rays both flag.
// The fast path is never silently wrong about what it skipped: it skips only space the mesh
// and (with check_front) the occupancy grid both call empty. Sample positions start at
// t_hit - band' rather than t_near, so results differ from the reference by the resampling and
// the tail's coarser quadrature only.
#include <cstdint>
#include <memory>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/pose.h"
#include "adf/field/field_renderer.h"
#include "adf/field/render_model.h"
#include "adf/geometry/triangle_mesh.h"

namespace adf {

class EmbreeScene;
class MeshHitFinder;
class OccupancyBoxes;

struct HybridRenderOptions {
  // Early termination, ray slots (tile_rays) and deferred colour; segment_samples is unused here
  // (the rounds below replace it).
  field::FieldRenderOptions field;
  // Working units marched in front of the mesh hit. 0.07 ~ two occupancy cells of the default
  // 128^3 grid (1/32 working units each): the mesh is an iso-surface of the same density the
  // weights come from, so the weight rises within a lattice cell or two of it.
  float band = 0.07f;
  float min_band_opacity = 0.5f;  // in (0, 1]: opacity by t_hit + band below this -> fallback
  bool check_front = true;        // fall back when occupied cells lie in front of the band
  // The transmittance tail: once a ray is past the band (fallback rays: at once) and its transmittance is below
  // tail_transmittance, it is marched on to the reference's 1e-4 with steps tail_step_scale times
  // longer. Every quantile up to 1 - tail_transmittance (t_low, t_mid, t_high) is then already
  // fixed on the reference lattice; only colour and opacity get the tail's <= tail_transmittance
  // of weight from the coarser quadrature. Soft surfaces spend most of their samples there (a
  // 5-minute synth model trained without the distortion loss: ~70 of ~110 per ray between
  // T = 0.05 and 1e-4; with it, the default, ~4 of ~26). 1 disables it.
  float tail_transmittance = 0.05f;  // in [0, 0.1]
  // Fast-path rays (not the fallback) march on a lattice band_step_scale times coarser than the
  // reference's up to the tail: the quantiles are interpolated inside intervals
  // (ray_quantiles.h), so a soft surface spread over many fine steps keeps its depths.
  int band_step_scale = 1;  // in [1, 8]
  int tail_step_scale = 8;           // in [1, 64]
  // Wavefront rounds (round_size.h: a round asks for the samples the last one's optical-depth
  // rate says are left to transmittance_min, within [min, max]; rounds change the batching
  // only, and when the tail switch is noticed). The first round covers the band in front of the
  // hit and the surface of a sharp field. Rays stream through a pool of field.tile_rays slots,
  // so short rounds still batch full network blocks; a ray's samples past its termination in
  // its last round are wasted, which short rounds keep few.
  int first_round_samples = 8;  // in [1, 64]
  int min_round_samples = 2;    // in [1, 64]
  int max_round_samples = 8;    // in [min_round_samples, 64]

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

struct HybridStats {
  std::int64_t rays = 0;
  std::int64_t mesh_rays = 0;          // finished on the fast path
  std::int64_t fallback_miss = 0;      // no mesh hit
  std::int64_t fallback_band = 0;      // transmittance still high after the band
  std::int64_t fallback_front = 0;     // occupied cells in front of the band
};

class HybridRenderer {
 public:
  // mesh_world: the mesh in the input world frame (as adf extract writes it); it is mapped to
  // the working frame with model.work_from_world(). The renderer keeps a reference to `model`,
  // which must outlive it (the front check's filter is built from its occupancy grid here).
  // Throws InputError when the mesh has no triangles.
  HybridRenderer(const field::RenderModel& model, const TriangleMesh& mesh_world,
                 const HybridRenderOptions& options = {});
  // The same with the mesh already in the working frame as a scene (model_mesh.h's
  // make_work_scene), which the caller may share with a HybridOcclusion: one BVH build.
  HybridRenderer(const field::RenderModel& model, std::shared_ptr<const EmbreeScene> scene_work,
                 const HybridRenderOptions& options = {});
  // Not from a temporary model (the reference would dangle).
  HybridRenderer(const field::RenderModel&&, const TriangleMesh&, const HybridRenderOptions& = {}) = delete;
  HybridRenderer(const field::RenderModel&&, std::shared_ptr<const EmbreeScene>,
                 const HybridRenderOptions& = {}) = delete;
  ~HybridRenderer();
  HybridRenderer(HybridRenderer&&) noexcept;
  HybridRenderer(const HybridRenderer&) = delete;
  HybridRenderer& operator=(const HybridRenderer&) = delete;

  // Same contract as field::render_rays. Thread-parallel over tiles; deterministic.
  void render_rays(const std::vector<Ray>& rays, std::vector<field::RenderedRay>& out,
                   HybridStats* stats = nullptr) const;
  // Same contract as field::render_view.
  field::RenderedView render_view(const Camera& camera, const Rigid3d& cam_from_world,
                                  HybridStats* stats = nullptr) const;
  // The same with other options for this call (e.g. a bake's foreground textures, which need no
  // label-grade depth); throws InputError when they are out of range.
  field::RenderedView render_view(const Camera& camera, const Rigid3d& cam_from_world,
                                  const HybridRenderOptions& options, HybridStats* stats = nullptr) const;

  const HybridRenderOptions& options() const { return options_; }

 private:
  void render_rays(const std::vector<Ray>& rays, const HybridRenderOptions& options,
                   std::vector<field::RenderedRay>& out, HybridStats* stats) const;

  const field::RenderModel* model_;  // not owned
  HybridRenderOptions options_;
  std::unique_ptr<MeshHitFinder> hits_;
  std::unique_ptr<OccupancyBoxes> boxes_;  // the front check's first filter (occupancy_boxes.h)
};

}  // namespace adf
