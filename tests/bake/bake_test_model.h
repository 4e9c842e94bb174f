#pragma once
// A tiny trained model for the bake tests: the field tests' analytic sphere scene, a small
// field, a few dozen steps (labels need not be good; the tests check mechanics), and its
// extracted mesh (input world frame, as adf extract writes it) for the hybrid renderer.
#include <tbb/global_control.h>

#include "adf/field/render_model.h"
#include "adf/field/trainer.h"
#include "adf/geometry/model_mesh.h"
#include "field/analytic_scene.h"

namespace adf::test {

inline const field::Model& tiny_bake_model() {
  static const field::Model model = [] {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    static const AnalyticScene a = make_analytic_scene(6, 32, 24);
    field::FieldConfig c;
    c.n_levels = 8;
    c.log2_hashmap_size = 14;
    c.finest_resolution_base = 128.0;
    field::TrainOptions o;
    o.steps = 60;
    o.target_samples_per_step = 1 << 13;
    o.threads = 2;
    o.seed = 3;
    field::Trainer trainer(a.scene, c, o);
    trainer.train();
    return trainer.model();
  }();
  return model;
}

// tiny_bake_model as it is, for the renderers (RenderModel::borrow: fp32 MLPs, the trained grid,
// no step table). wavefront_test.cpp builds one prepared as adf bake prepares it.
inline const field::RenderModel& tiny_bake_render_model() {
  static const field::RenderModel model = field::RenderModel::borrow(tiny_bake_model());
  return model;
}

// Coarse (64^3 lattice, no colours) to keep the tests fast; the hybrid path only needs a mesh
// that roughly agrees with the field. Iso level 1 (not 10): 60 steps leave the sphere's shell
// far from opaque.
inline const TriangleMesh& tiny_bake_mesh() {
  static const TriangleMesh mesh = [] {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    ModelMeshOptions o;
    o.resolution = 64;
    o.colors = false;
    o.density_threshold = 1.0f;
    return extract_model_mesh(tiny_bake_model(), o);
  }();
  return mesh;
}

}  // namespace adf::test
