// The wavefront loop shared by the renderers (field/wavefront.h): a ray's samples, and so its
// outputs, do not depend on the pool of ray slots it shares network batches with or on the
// round sizes, for the field marching policy and for the AO policies of HybridOcclusion. On the
// tiny trained sphere of the bake tests, prepared for rendering as a bake prepares it (fp16
// grid, refined occupancy and its step table).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "adf/field/field_renderer.h"
#include "adf/field/render_model.h"
#include "adf/geometry/hybrid_occlusion.h"
#include "bake_test_model.h"
#include "field/rendered_rays.h"

namespace adf {
namespace {

// Built once: the tiny model prepared as adf bake prepares it (the default RenderModelOptions).
const field::RenderModel& render_model() {
  static const field::RenderModel model(test::tiny_bake_model());
  return model;
}

std::vector<Ray> view_rays(const field::Model& model, int view) {
  const Camera& camera = model.cameras[0];
  const RayGenerator gen(camera, model.views[static_cast<size_t>(view)].cam_from_world, model.work_from_world);
  std::vector<Ray> rays;
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) rays.push_back(gen.pixel_center_ray(u, v));
  return rays;
}

TEST(Wavefront, FieldMarchingDoesNotDependOnThePoolOrTheRounds) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const field::RenderModel& model = render_model();
  ASSERT_NE(model.step_table(), nullptr);  // the step-table path, as in a bake
  const std::vector<Ray> rays = view_rays(model.model(), 1);
  std::vector<field::RenderedRay> standard, lone, odd;
  field::render_rays(model, rays, standard);  // 256 slots, rounds of up to 16 samples
  field::FieldRenderOptions one;
  one.tile_rays = 1;  // every ray alone in its batches, one sample a round
  one.segment_samples = 1;
  field::render_rays(model, rays, lone, one);
  field::FieldRenderOptions seven;
  seven.tile_rays = 7;  // pools refilled many times, rounds of up to 5
  seven.segment_samples = 5;
  field::render_rays(model, rays, odd, seven);
  int opaque = 0;
  for (const field::RenderedRay& r : standard) opaque += r.opacity > 0.5f;
  ASSERT_GT(opaque, 0);  // some rays reach the sphere
  // n_samples may differ: a ray's last round marches samples past its termination, as many as
  // the round size leaves.
  test::expect_same_rays(standard, lone, /*same_samples=*/false);
  test::expect_same_rays(standard, odd, /*same_samples=*/false);
}

TEST(Wavefront, OcclusionDoesNotDependOnThePool) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const field::RenderModel& render = render_model();
  const field::Model& model = render.model();
  const field::RenderedView view =
      field::render_view(render, model.cameras[0], model.views[0].cam_from_world);
  const Rigid3d world_from_cam = model.views[0].cam_from_world.inverse();
  std::vector<Eigen::Vector3d> points;
  for (int y = 0; y < model.cameras[0].height; ++y)
    for (int x = 0; x < model.cameras[0].width; ++x)
      if (std::isfinite(view.depth_z.at(x, y)))
        points.push_back(world_from_cam *
                         (model.cameras[0].pixel_center_ray(x, y) * static_cast<double>(view.depth_z.at(x, y))));
  ASSERT_GT(points.size(), 50u);
  const Rigid3d& cam_from_world_j = model.views[3].cam_from_world;
  HybridOcclusionOptions narrow;
  narrow.chunk_rays = 3;  // tasks of 48 queries through 3 slots
  const HybridOcclusion a(render, test::tiny_bake_mesh()), b(render, test::tiny_bake_mesh(), narrow);
  HybridOcclusionStats stats_a, stats_b;
  const std::vector<float> ao_a = a.occlusion_ao(cam_from_world_j, points, 0.03, &stats_a);
  const std::vector<float> ao_b = b.occlusion_ao(cam_from_world_j, points, 0.03, &stats_b);
  EXPECT_EQ(ao_a, ao_b);
  EXPECT_EQ(stats_a.samples_evaluated, stats_b.samples_evaluated);
  EXPECT_EQ(stats_a.full, stats_b.full);
  EXPECT_EQ(stats_a.queries, stats_b.queries);
}

}  // namespace
}  // namespace adf
