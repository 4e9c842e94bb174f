#pragma once
// What every renderer of a trained field reads (field_renderer.h, wavefront.h, the hybrid
// renderer and occlusion, bake, validate, adf render): an immutable model prepared for
// rendering, built once from a trained Model.
//
// RenderModel(trained, options) takes the model (move it in when it is not needed afterwards:
// nothing is copied) and, in this order,
//  1. freezes the field's inference snapshots (radiance_field.h): the fp16 hash grid (where the
//     config has a packing: 2 features a level) and, unless options.fp32_mlp, the bf16 MLP
//     layers (where the CPU has AVX512-BF16);
//  2. builds the step table of march's lattice from march.t_near (box_step_table.h), which the
//     renderers' cursors use to cross empty runs;
//  3. replaces the occupancy grid by refine_occupancy_grid(grid, density, occupancy_refine)
//     (render_occupancy.h), the density being the frozen field's: the one the renderers
//     evaluate.
// Nothing can change it afterwards (const access only), so its snapshots and grid never go
// stale. Copies share the prepared model.
//
// RenderModel::borrow(model) is a view of a training model as it is (fp32 unless the caller
// froze it, the trained occupancy grid, no step table), for renders between training steps (the
// stop rule's probe, held-out PSNR, mesh vertex colours): valid while the model is alive and
// unchanged; borrowing neither copies nor modifies it.
//
// The header pulls in the field's inference side only (radiance_field.h without the training
// workspace, gradient buffers or SIMD kernels): geometry, bake, validate and the tools include it.
#include <Eigen/Core>
#include <memory>

#include "adf/core/pose.h"
#include "adf/field/box_step_table.h"
#include "adf/field/model.h"
#include "adf/field/occupancy_grid.h"
#include "adf/field/radiance_field.h"
#include "adf/field/ray_marcher.h"

namespace adf::field {

struct RenderModelOptions {
  // The renderers march the trained occupancy grid refined this many times inside the unit box
  // (render_occupancy.h): 2 (default) or 4; 1 marches the trained grid as it is.
  int occupancy_refine = 2;
  // The MLP layers in fp32 instead of bf16 (the fp16 grid snapshot is used either way).
  bool fp32_mlp = false;
  // Throws adf::InputError naming the field (check_occupancy_refine's message).
  void check() const;
};

class RenderModel {
 public:
  // Prepares `trained` for rendering (steps 1-3 above). Throws InputError for bad options.
  explicit RenderModel(Model trained, const RenderModelOptions& options = {});
  // A non-owning view of `model` as it is (see above): valid while `model` is alive and unchanged.
  static RenderModel borrow(const Model& model);

  // The model: metadata (cameras, views, holdout_pairs, scene_source, downscale, steps) and,
  // unless borrowed, the frozen field and the refined occupancy grid.
  const Model& model() const { return *model_; }
  const RadianceField& field() const { return model_->field; }
  const OccupancyGrid& occupancy() const { return model_->occupancy; }
  const RayMarchOptions& march() const { return model_->march; }
  // march's lattice from march.t_near as a table; null for a borrowed model.
  const BoxStepTable* step_table() const { return step_table_.get(); }
  const Sim3d& work_from_world() const { return model_->work_from_world; }
  const Eigen::Vector3f& background() const { return model_->background; }
  // True for RenderModel::borrow's views, false for models prepared by the constructor.
  bool borrowed() const { return borrowed_; }
  // "bf16" when the MLP layers run in bf16 (a frozen network snapshot), else "fp32" (manifests,
  // validation reports, bench output).
  const char* mlp_precision() const;

  // Model::density_work of the model: sigma (1 / working units) at working-frame positions;
  // thread-safe.
  void density_work(const float* positions_work, int n, float* sigma_out) const {
    model_->density_work(positions_work, n, sigma_out);
  }

 private:
  RenderModel(std::shared_ptr<const Model> model, std::shared_ptr<const BoxStepTable> step_table,
              bool borrowed);

  std::shared_ptr<const Model> model_;
  std::shared_ptr<const BoxStepTable> step_table_;
  bool borrowed_ = false;
};

}  // namespace adf::field
