#pragma once
// What renders a bake's frames and answers its AO_occ queries: the field path (occupancy-grid
// marching from the camera, field_renderer.h, and the reference AO, hybrid_occlusion.h's
// field_occlusion_ao) or the hybrid path (the extracted mesh skips empty space: HybridRenderer
// for the frames, HybridOcclusion for AO_occ). Both give the same outputs up to the hybrid
// path's documented resampling and early-termination differences.
#include <memory>
#include <string>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/pose.h"
#include "adf/field/field_renderer.h"
#include "adf/field/render_model.h"
#include "adf/geometry/hybrid_occlusion.h"
#include "adf/geometry/hybrid_renderer.h"
#include "adf/geometry/triangle_mesh.h"

namespace adf::bake {

// Auto: hybrid when a mesh is given, field otherwise.
enum class RendererChoice { Auto, Field, Hybrid };

// "auto", "field", "hybrid".
const char* renderer_name(RendererChoice choice);
// Throws InputError naming `source` unless `name` is one of renderer_name's values.
RendererChoice parse_renderer(const std::string& name, const std::string& source);

// Early termination of a bake's rays. Its frames are 8-bit, so rays stop at transmittance 1e-3
// rather than the reference renderers' 1e-4 (float outputs): a pixel's colour changes by at most
// 1e-3 per channel (a quarter of an 8-bit level; with deferred colour's budget, at most half a
// level), its opacity by at most 1e-3. The depth quantiles (t_low, t_mid, t_high: cumulative
// weight 0.1, 0.5, 0.9) are reached long before transmittance 0.1, so the depths, M_conf and M_dc
// are unchanged; AO_occ (threshold 0.3) changes by at most 1e-3 (hybrid_occlusion.h's bound).
inline constexpr float kBakeTransmittanceMin = 1e-3f;

// FieldRenderOptions with the bake's early termination.
field::FieldRenderOptions bake_field_render_options();

struct HybridBakeOptions {
  HybridRenderOptions render;
  // Foreground textures (pair_job.h): only their colour is used, so the fast path's band is
  // marched on a lattice twice as coarse (band_step_scale 2): ~1.2x faster half-resolution renders
  // at 42-43 dB against the field path instead of 51 dB (docs/benchmarks.md, rendering).
  HybridRenderOptions texture;
  HybridOcclusionOptions occlusion;
  HybridBakeOptions();
};

class PairRenderer {
 public:
  // Both keep a reference to `model`, which must outlive the renderer.
  // The field path.
  explicit PairRenderer(const field::RenderModel& model);
  // The hybrid path; mesh_world in the input world frame (MODEL/mesh.ply). Throws InputError when
  // the mesh has no triangles.
  PairRenderer(const field::RenderModel& model, const TriangleMesh& mesh_world,
               const HybridBakeOptions& options = {});
  // Not from a temporary model (the reference would dangle).
  explicit PairRenderer(const field::RenderModel&&) = delete;
  PairRenderer(const field::RenderModel&&, const TriangleMesh&, const HybridBakeOptions& = {}) = delete;
  ~PairRenderer();
  PairRenderer(PairRenderer&&) noexcept;
  PairRenderer(const PairRenderer&) = delete;
  PairRenderer& operator=(const PairRenderer&) = delete;

  // Field or Hybrid, never Auto.
  RendererChoice kind() const { return hybrid_ ? RendererChoice::Hybrid : RendererChoice::Field; }
  const field::RenderModel& model() const { return *model_; }

  field::RenderedView render_view(const Camera& camera, const Rigid3d& cam_from_world) const;
  // A foreground texture's view: render_view with HybridBakeOptions::texture on the hybrid path,
  // render_view itself on the field path.
  Image8 render_texture(const Camera& camera, const Rigid3d& cam_from_world) const;
  // AO_occ per point (bake_pair.h): points in the input world frame, NaN: no point (AO 1).
  std::vector<float> occlusion_ao(const Rigid3d& cam_from_world_j, const std::vector<Eigen::Vector3d>& points_world,
                                  double margin_frac) const;

 private:
  const field::RenderModel* model_;  // not owned
  field::FieldRenderOptions field_options_ = bake_field_render_options();
  std::unique_ptr<HybridRenderer> hybrid_;
  HybridRenderOptions texture_options_;
  std::unique_ptr<HybridOcclusion> occlusion_;
};

// The renderer `choice` asks for: Auto -> hybrid when mesh_world is non-null (and has
// triangles), else field. Throws InputError naming `source` when Hybrid is asked for without a
// mesh. The renderer keeps a reference to `model`, as PairRenderer's constructors do.
PairRenderer make_pair_renderer(const field::RenderModel& model, const TriangleMesh* mesh_world,
                                RendererChoice choice, const std::string& source,
                                const HybridBakeOptions& options = {});
PairRenderer make_pair_renderer(const field::RenderModel&&, const TriangleMesh*, RendererChoice,
                                const std::string&, const HybridBakeOptions& = {}) = delete;

}  // namespace adf::bake
