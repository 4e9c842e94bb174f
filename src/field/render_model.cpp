#include "adf/field/render_model.h"

#include <utility>

#include "adf/field/render_occupancy.h"

namespace adf::field {

void RenderModelOptions::check() const { check_occupancy_refine(occupancy_refine, "render model options"); }

RenderModel::RenderModel(Model trained, const RenderModelOptions& options) {
  options.check();
  // The renderers (and the refinement below) evaluate the fp16 snapshot of the hash grid and
  // the bf16 snapshot of the MLPs.
  trained.field.freeze_inference_grid();
  if (!options.fp32_mlp) trained.field.freeze_inference_network();
  step_table_ = std::make_shared<const BoxStepTable>(trained.march.t_near, trained.march.spacing);
  trained.occupancy =
      refine_occupancy_grid(trained.occupancy, trained.density_fn(), options.occupancy_refine);
  model_ = std::make_shared<const Model>(std::move(trained));
}

RenderModel::RenderModel(std::shared_ptr<const Model> model, std::shared_ptr<const BoxStepTable> step_table,
                         bool borrowed)
    : model_(std::move(model)), step_table_(std::move(step_table)), borrowed_(borrowed) {}

RenderModel RenderModel::borrow(const Model& model) {
  // The aliasing constructor with an empty owner: points at `model`, owns nothing.
  return RenderModel(std::shared_ptr<const Model>(std::shared_ptr<const Model>(), &model), nullptr, true);
}

const char* RenderModel::mlp_precision() const { return field().has_inference_network() ? "bf16" : "fp32"; }

}  // namespace adf::field
