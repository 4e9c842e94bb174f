// RenderModel (field/render_model.h): a model prepared for rendering renders exactly what a copy
// prepared by hand renders (snapshots frozen, then the grid refined from the frozen density);
// a borrowed one renders the training model as it is and changes nothing.
#include "adf/field/render_model.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "adf/core/error.h"
#include "adf/field/field_renderer.h"
#include "adf/field/mlp_bf16.h"
#include "adf/field/render_occupancy.h"
#include "adf/field/trainer.h"
#include "analytic_scene.h"
#include "rendered_rays.h"
#include "test_fields.h"

namespace adf::field {
namespace {

// The analytic sphere trained briefly (as tests/geometry/hybrid_renderer_test.cpp), once per
// run, with its occupancy grid replaced by a 32^3 one updated from the trained density: pruned
// cells for the renderers to skip, a few occupied ones inside the unit box for the refinement,
// and small enough to refine 4 times (128^3) in a test.
const Model& trained_sphere() {
  static const Model model = [] {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    const test::AnalyticScene a = test::make_analytic_scene(6, 32, 24);
    FieldConfig c;
    c.n_levels = 8;
    c.log2_hashmap_size = 14;
    c.finest_resolution_base = 128.0;
    TrainOptions o;
    o.steps = 150;
    o.target_samples_per_step = 1 << 14;
    o.threads = 2;
    o.seed = 3;
    Trainer trainer(a.scene, c, o);
    trainer.train();
    Model m = trainer.model();
    OccupancyGridOptions grid;
    grid.resolution = 32;
    m.occupancy = OccupancyGrid(grid);
    m.occupancy.update(m.density_fn());
    return m;
  }();
  return model;
}

// Occupied cells of the grid inside the unit box [-1,1]^3 (the middle half of the contracted cube),
// where refine_occupancy_grid evaluates the density.
int occupied_in_box(const OccupancyGrid& grid) {
  const int r = grid.resolution();
  int n = 0;
  for (int i = r / 4; i < 3 * r / 4; ++i)
    for (int j = r / 4; j < 3 * r / 4; ++j)
      for (int k = r / 4; k < 3 * r / 4; ++k) n += grid.occupied(Eigen::Vector3i(i, j, k));
  return n;
}

// What RenderModel's constructor is documented to do, on a copy.
Model prepared_by_hand(const Model& trained, const RenderModelOptions& options) {
  Model m = trained;
  m.field.freeze_inference_grid();
  if (!options.fp32_mlp) m.field.freeze_inference_network();
  m.occupancy = refine_occupancy_grid(m.occupancy, m.density_fn(), options.occupancy_refine);
  return m;
}

// Pixel-centre rays of two training views, working frame.
std::vector<Ray> view_rays(const Model& model) {
  std::vector<Ray> rays;
  for (const int v : {0, 3}) {
    const Camera& camera =
        model.cameras[static_cast<size_t>(model.views[static_cast<size_t>(v)].camera_index)];
    const RayGenerator gen(camera, model.views[static_cast<size_t>(v)].cam_from_world, model.work_from_world);
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) rays.push_back(gen.pixel_center_ray(x, y));
  }
  return rays;
}

std::vector<RenderedRay> render(const RenderModel& model, const std::vector<Ray>& rays) {
  std::vector<RenderedRay> out;
  render_rays(model, rays, out);
  return out;
}

void expect_same_grid(const OccupancyGrid& a, const OccupancyGrid& b) {
  ASSERT_EQ(a.resolution(), b.resolution());
  EXPECT_EQ(a.threshold(), b.threshold());
  EXPECT_EQ(a.update_count(), b.update_count());
  EXPECT_EQ(a.values(), b.values());
  for (std::int64_t i = 0; i < a.n_cells(); ++i) ASSERT_EQ(a.occupied(i), b.occupied(i)) << "cell " << i;
}

TEST(RenderModel, RendersWhatAModelPreparedByHandRenders) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const Model& trained = trained_sphere();
  ASSERT_GT(trained.occupancy.update_count(), 0);
  ASSERT_LT(trained.occupancy.occupied_count(), trained.occupancy.n_cells());  // something to skip
  ASSERT_GT(occupied_in_box(trained.occupancy), 0);                            // something to refine
  // Refining from the fp32 density gives other cell values than from the frozen one, so the
  // comparison below also checks the order (freeze, then refine).
  EXPECT_NE(refine_occupancy_grid(trained.occupancy, trained.density_fn(), 2).values(),
            prepared_by_hand(trained, {}).occupancy.values());
  const std::vector<Ray> rays = view_rays(trained);
  int opaque = 0;
  for (const int refine : {1, 2, 4})
    for (const bool fp32_mlp : {false, true}) {
      SCOPED_TRACE("occupancy_refine " + std::to_string(refine) + (fp32_mlp ? ", fp32" : ", bf16"));
      const RenderModelOptions options{.occupancy_refine = refine, .fp32_mlp = fp32_mlp};
      const RenderModel model(trained, options);
      const Model by_hand = prepared_by_hand(trained, options);
      EXPECT_FALSE(model.borrowed());
      ASSERT_NE(model.step_table(), nullptr);
      EXPECT_EQ(model.occupancy().resolution(), 32 * refine);
      expect_same_grid(model.occupancy(), by_hand.occupancy);
      EXPECT_TRUE(model.field().has_inference_grid());  // F = 2 features a level: an fp16 packing
      EXPECT_EQ(model.field().has_inference_network(), by_hand.field.has_inference_network());
      EXPECT_EQ(std::string(model.mlp_precision()), !fp32_mlp && bf16_layers_supported() ? "bf16" : "fp32");
      // The reference renders without a step table (borrowed): the table is bit-identical to
      // stepping the lattice (box_step_table.h), so the outputs must be too.
      const std::vector<RenderedRay> out = render(model, rays);
      adf::test::expect_same_rays(out, render(RenderModel::borrow(by_hand), rays), /*same_samples=*/true);
      for (const RenderedRay& r : out) opaque += r.opacity > 0.5f;
    }
  EXPECT_GT(opaque, 0);  // the rays reach the sphere
}

TEST(RenderModel, MovingTheModelInCopiesNoParameters) {
  Model trained(test::kernel_test_config());
  const float* params = std::as_const(trained.field).params().data();
  const RenderModel model(std::move(trained));
  EXPECT_EQ(model.field().params().data(), params);
  // Copies share the prepared model.
  const RenderModel copy = model;
  EXPECT_EQ(&copy.model(), &model.model());
  EXPECT_EQ(copy.step_table(), model.step_table());
}

TEST(RenderModel, BorrowRendersTheTrainingModelAsItIsAndChangesNothing) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  Model trained = trained_sphere();
  const Model pristine = trained;  // compared with below: nothing may touch `trained`
  const std::vector<Ray> rays = view_rays(trained);

  const RenderModel borrowed = RenderModel::borrow(trained);
  EXPECT_TRUE(borrowed.borrowed());
  EXPECT_EQ(&borrowed.model(), &trained);  // a view, not a copy
  EXPECT_EQ(&borrowed.field(), &trained.field);
  EXPECT_EQ(&borrowed.occupancy(), &trained.occupancy);
  EXPECT_EQ(borrowed.step_table(), nullptr);
  EXPECT_EQ(std::string(borrowed.mlp_precision()), "fp32");
  const std::vector<RenderedRay> before = render(borrowed, rays);

  // Preparing a copy for rendering leaves the training model as it was: no snapshots, its grid.
  const RenderModel prepared(trained);
  EXPECT_FALSE(trained.field.has_inference_grid());
  EXPECT_FALSE(trained.field.has_inference_network());
  expect_same_grid(trained.occupancy, pristine.occupancy);

  // The borrowed model renders the same before and after, and what an untouched copy renders.
  adf::test::expect_same_rays(before, render(borrowed, rays), /*same_samples=*/true);
  adf::test::expect_same_rays(before, render(RenderModel::borrow(pristine), rays), /*same_samples=*/true);
  // It renders the fp32 field on the trained grid, not the prepared model: the snapshots'
  // rounding moves densities and colours.
  const std::vector<RenderedRay> frozen = render(prepared, rays);
  int differ = 0;
  for (size_t i = 0; i < rays.size(); ++i)
    differ += std::memcmp(before[i].rgb.data(), frozen[i].rgb.data(), sizeof(float) * 3) != 0;
  EXPECT_GT(differ, 0);
  EXPECT_FALSE(trained.field.has_inference_grid());
}

TEST(RenderModel, OptionsAreChecked) {
  for (const int ok : {1, 2, 4}) EXPECT_NO_THROW((RenderModelOptions{.occupancy_refine = ok}.check()));
  for (const int bad : {0, 3, 8, -2}) {
    try {
      RenderModelOptions{.occupancy_refine = bad}.check();
      FAIL() << "expected an InputError for " << bad;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("render model options"), std::string::npos) << what;
      EXPECT_NE(what.find("occupancy_refine"), std::string::npos) << what;
      EXPECT_NE(what.find(std::to_string(bad)), std::string::npos) << what;
    }
  }
  EXPECT_THROW(RenderModel(Model(test::kernel_test_config()), {.occupancy_refine = 3}), InputError);
}

}  // namespace
}  // namespace adf::field
