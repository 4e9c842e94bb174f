#include "adf/geometry/mesh_distance.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <numbers>
#include <random>

#include "adf/core/error.h"
#include "geometry/test_meshes.h"

namespace adf {
namespace {

// A w x h rectangle in the plane z = height, two triangles facing +z.
TriangleMesh make_rectangle(float w, float h, float height) {
  TriangleMesh m;
  m.vertices = {{0, 0, height}, {w, 0, height}, {w, h, height}, {0, h, height}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

// Largest distance between a UV sphere's facets and its true sphere: the sagitta of the
// longest chord, 1 - cos(half the largest angular step), times the radius.
double uv_sphere_sag(float radius, int rings, int segments) {
  const double step = std::max(std::numbers::pi / rings, 2.0 * std::numbers::pi / segments);
  return static_cast<double>(radius) * (1.0 - std::cos(0.5 * step)) * 2.0;  // x2: a quad's centre lies off both chords
}

TEST(MeshDistance, PointsAgainstOneTriangleMatchClosedForms) {
  TriangleMesh tri;
  tri.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.triangles = {{0, 1, 2}};
  const MeshDistance d(tri);
  // 1e-6: float input coordinates, double arithmetic.
  EXPECT_NEAR(d.distance({0.2f, 0.2f, 0.5f}), 0.5, 1e-6);                 // above the interior
  EXPECT_NEAR(d.distance({-1.0f, -1.0f, 0.0f}), std::sqrt(2.0), 1e-6);    // beyond vertex 0
  EXPECT_NEAR(d.distance({0.5f, -0.3f, 0.4f}), 0.5, 1e-6);                // beyond edge 0-1: hypot(0.3, 0.4)
  EXPECT_NEAR(d.distance({1.0f, 1.0f, 0.0f}), std::sqrt(0.5), 1e-6);      // beyond the hypotenuse
}

TEST(MeshDistance, ParallelRectanglesAreTheirOffsetApart) {
  const TriangleMesh a = make_rectangle(1.0f, 1.0f, 0.0f);
  const TriangleMesh b = make_rectangle(1.0f, 1.0f, 0.01f);
  const std::vector<Eigen::Vector3f> points = sample_surface(a, 2000, 5);
  ASSERT_EQ(points.size(), 2000u);
  const std::vector<double> dist = MeshDistance(b).distances(points);
  for (const double x : dist) EXPECT_NEAR(x, 0.01, 1e-6);  // 1e-6: float coordinates of 0.01
}

TEST(MeshDistance, SpheresOfRadiusOneAndOnePointZeroOneAreAHundredthApart) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const int rings = 96, segments = 192;
  const TriangleMesh inner = test::make_uv_sphere(Eigen::Vector3f::Zero(), 1.0f, rings, segments);
  const TriangleMesh outer = test::make_uv_sphere(Eigen::Vector3f::Zero(), 1.01f, rings, segments);
  // Tessellation: each mesh lies within its sagitta inside its sphere, so every distance is
  // 0.01 within the larger sagitta (~3e-4 here); exactly 0.01 between the analytic spheres.
  const double tol = uv_sphere_sag(1.01f, rings, segments) + 1e-6;  // + float coordinates
  MeshComparisonOptions options;
  options.samples = 20000;
  const MeshComparison c = compare_meshes(inner, outer, options);
  EXPECT_NEAR(c.samples_to_true.mean, 0.01, tol);
  EXPECT_NEAR(c.samples_to_true.max, 0.01, tol);
  EXPECT_NEAR(c.true_to_extracted.mean, 0.01, tol);
  EXPECT_NEAR(c.chamfer(), 0.01, tol);
  // Vertices lie on the analytic sphere, so they are 0.01 minus at most the outer sagitta away.
  EXPECT_NEAR(c.vertices_to_true.mean, 0.01, tol);
  // Extent: the true samples' box diagonal, 2 sqrt(3) 1.01 less how far the extreme samples
  // fall short of the box faces (0.5%: with 20000 points the cap beyond the extreme one holds
  // ~1/20000 of the area, a shortfall ~1e-4 of the radius).
  EXPECT_NEAR(c.extent, 2.0 * std::sqrt(3.0) * 1.01, 0.005 * c.extent);
  // Coverage: every true point is within 0.01 + sag, so the default 1% tolerance (~0.035)
  // covers all of them and half of 0.01 none.
  EXPECT_EQ(c.coverage, 1.0);
  options.coverage_tolerance_share = 0.005 / c.extent;
  EXPECT_EQ(compare_meshes(inner, outer, options).coverage, 0.0);
}

TEST(MeshDistance, HalfAMeshCoversHalfTheTruth) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const TriangleMesh truth = test::make_uv_sphere(Eigen::Vector3f::Zero(), 1.0f, 48, 96);
  TriangleMesh half = truth;
  std::erase_if(half.triangles, [&](const Eigen::Vector3i& t) {
    return (truth.vertices[static_cast<size_t>(t[0])] + truth.vertices[static_cast<size_t>(t[1])] +
            truth.vertices[static_cast<size_t>(t[2])]).z() < 0.0f;
  });
  MeshComparisonOptions options;
  options.samples = 20000;
  options.coverage_tolerance_share = 0.001;
  const MeshComparison c = compare_meshes(half, truth, options);
  EXPECT_LT(c.vertices_to_true.max, 1e-6);  // 1e-6: the same vertices, float coordinates
  EXPECT_LT(c.samples_to_true.max, 1e-6);   // 1e-6: the same triangles
  // 0.02: binomial sd of 20000 draws at p = 0.5 is 0.0035, plus the tolerance band's sliver
  // (0.0035 of ~3.5 units: about 0.1% of the sphere's area) just below the equator.
  EXPECT_NEAR(c.coverage, 0.5, 0.02);
  // The uncovered half is on average ~0.7 away (mean chord to the equator's circle); only its
  // size matters here: far from 0.
  EXPECT_GT(c.true_to_extracted.mean, 0.2);
  // A region holding only the upper half scores only it: then everything is covered.
  options.region = Eigen::AlignedBox3f(Eigen::Vector3f(-2, -2, 0.05f), Eigen::Vector3f(2, 2, 2));
  EXPECT_EQ(compare_meshes(half, truth, options).coverage, 1.0);
}

TEST(MeshDistance, SurfaceSamplesAreUniformByAreaAndSeeded) {
  // Two triangles of areas 0.5 and 1.5: a quarter of the samples on the first.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {8, 0, 0}, {5, 1, 0}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}};
  const std::vector<Eigen::Vector3f> p = sample_surface(m, 40000, 11);
  ASSERT_EQ(p.size(), 40000u);
  int first = 0;
  for (const Eigen::Vector3f& x : p) {
    first += x.x() < 2.0f;
    EXPECT_GE(x.y(), 0.0f);
  }
  // 0.01: about 4.6 binomial sd (0.0022) of 40000 draws at p = 0.25.
  EXPECT_NEAR(first / 40000.0, 0.25, 0.01);
  EXPECT_EQ(sample_surface(m, 100, 11), sample_surface(m, 100, 11));
  EXPECT_NE(sample_surface(m, 100, 11), sample_surface(m, 100, 12));
}

TEST(MeshDistance, MeshesWithoutAreaAndBadOptionsAreClearErrors) {
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_THROW(MeshDistance{flat}, InputError);
  EXPECT_TRUE(sample_surface(flat, 10, 1).empty());
  const TriangleMesh sphere = test::make_uv_sphere(Eigen::Vector3f::Zero(), 1.0f, 8, 16);
  MeshComparisonOptions options;
  options.samples = 100;
  options.region = Eigen::AlignedBox3f(Eigen::Vector3f::Constant(5), Eigen::Vector3f::Constant(6));
  EXPECT_THROW(compare_meshes(sphere, sphere, options), InputError);  // nothing inside the region
  options = {};
  options.coverage_tolerance_share = 0.0;
  EXPECT_THROW(options.check(), InputError);
}

}  // namespace
}  // namespace adf
