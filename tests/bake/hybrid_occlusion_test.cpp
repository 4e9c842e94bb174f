// The Embree fast path of AO_occ (geometry/hybrid_occlusion.h) against the reference marching
// (bake::occlusion_ao), on the tiny trained sphere.
#include "adf/geometry/hybrid_occlusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "adf/bake/bake_pair.h"
#include "adf/core/error.h"
#include "adf/field/field_renderer.h"
#include "bake_test_model.h"
#include "geometry/test_meshes.h"

namespace adf {
namespace {

constexpr double kMargin = 0.03;  // BakePairOptions::ao_margin_frac's default

// Frame i's surface points (rendered depth) plus points spread through the sphere's volume
// and beyond it (many hidden from camera j), and a few without a point (NaN).
std::vector<Eigen::Vector3d> query_points(const field::RenderModel& model, int view_i) {
  const Camera& camera = model.model().cameras[0];
  const Rigid3d& cam_from_world_i = model.model().views[static_cast<size_t>(view_i)].cam_from_world;
  const field::RenderedView view = field::render_view(model, camera, cam_from_world_i);
  const Rigid3d world_from_cam_i = cam_from_world_i.inverse();
  std::vector<Eigen::Vector3d> points;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const float z = view.depth_z.at(x, y);
      if (std::isfinite(z)) points.push_back(world_from_cam_i * (camera.pixel_center_ray(x, y) * static_cast<double>(z)));
    }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  for (int k = 0; k < 400; ++k) points.emplace_back(u(rng), u(rng), u(rng));
  points.insert(points.begin() + 7, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  return points;
}

void expect_equal_to_reference(const field::RenderModel& model, const TriangleMesh& mesh,
                               const HybridOcclusionOptions& o, HybridOcclusionStats& stats) {
  const std::vector<Eigen::Vector3d> points = query_points(model, 0);
  const Rigid3d& cam_from_world_j = model.model().views[3].cam_from_world;
  const std::vector<float> reference = bake::occlusion_ao(model, cam_from_world_j, points, kMargin);
  const HybridOcclusion fast(model, mesh, o);
  const std::vector<float> ao = fast.occlusion_ao(cam_from_world_j, points, kMargin, &stats);
  ASSERT_EQ(ao.size(), reference.size());
  for (size_t p = 0; p < ao.size(); ++p)
    // transmittance_min: the documented early-termination bound; 2e-5: float rounding of sums of
    // up to ~1e3 optical thicknesses taken segment by segment instead of in one pass.
    ASSERT_NEAR(ao[p], reference[p], o.transmittance_min + 2e-5f) << "point " << p;
  EXPECT_EQ(ao[7], 1.0f);  // no point: AO 1, as in the reference
}

TEST(HybridOcclusion, EqualsTheReferenceWithinTheTerminationBound) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  HybridOcclusionStats stats;
  expect_equal_to_reference(test::tiny_bake_render_model(), test::tiny_bake_mesh(), {}, stats);
  // The tiny model is nowhere near opaque (T never falls below 1e-4): full marches here; the
  // early-stop branches are exercised below with a coarser bound.
  EXPECT_GT(stats.full, 0);
  EXPECT_EQ(stats.queries, stats.empty + stats.early_stop + stats.full);
}

TEST(HybridOcclusion, EarlyStopsStayWithinTheBound) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  HybridOcclusionOptions o;
  o.band = 0.01f;  // forward samples start right at the mesh: the occupied shell in front is a prefix
  // A coarse bound, so that the tiny (barely opaque) model stops rays early (its occupancy grid
  // leaves no prefix to skip: the mesh-hit rays' prefixes are evaluated only when they must be);
  // the answers must still be within it.
  o.transmittance_min = 0.3f;
  HybridOcclusionStats stats;
  expect_equal_to_reference(test::tiny_bake_render_model(), test::tiny_bake_mesh(), o, stats);
  EXPECT_GT(stats.early_stop, 0);
  EXPECT_EQ(stats.queries, stats.empty + stats.early_stop + stats.full);
}

TEST(HybridOcclusion, AWrongMeshIsNeverSilentlyWrong) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const field::RenderModel& model = test::tiny_bake_render_model();
  // A sphere of half the size inside the real one and one off to the side in empty space: the
  // mesh disagrees with the field everywhere.
  TriangleMesh mesh = test::make_uv_sphere(Eigen::Vector3f::Zero(), 0.25f, 16, 32);
  const TriangleMesh other = test::make_uv_sphere(Eigen::Vector3f(0.0f, 0.0f, 0.9f), 0.2f, 16, 32);
  mesh.append(other);
  HybridOcclusionStats stats;
  expect_equal_to_reference(model, mesh, {}, stats);
}

TEST(HybridOcclusion, OptionsAreChecked) {
  HybridOcclusionOptions o;
  o.transmittance_min = 0.0f;
  EXPECT_THROW(o.check(), InputError);
  o = {};
  o.segment_samples = 0;
  EXPECT_THROW(o.check(), InputError);
  EXPECT_THROW(HybridOcclusion(test::tiny_bake_render_model(), TriangleMesh{}), InputError);
}

}  // namespace
}  // namespace adf
