#include "adf/geometry/marching_cubes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <utility>

namespace adf {
namespace {

// Every directed edge appears once and its reverse once: closed, edge-manifold, and
// consistently oriented.
::testing::AssertionResult closed_and_oriented(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) ++directed[{t[c], t[(c + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return ::testing::AssertionFailure() << "edge " << edge.first << "-" << edge.second << " used " << count << " times in one direction";
    if (!directed.count({edge.second, edge.first}))
      return ::testing::AssertionFailure() << "edge " << edge.first << "-" << edge.second << " is on a boundary";
  }
  return ::testing::AssertionSuccess();
}

int euler_characteristic(const TriangleMesh& mesh) {
  // Closed triangle mesh: E = 3F / 2.
  return static_cast<int>(mesh.num_vertices()) - static_cast<int>(3 * mesh.num_triangles() / 2) +
         static_cast<int>(mesh.num_triangles());
}

double signed_volume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles)
    volume += mesh.vertices[static_cast<std::size_t>(t[0])].cast<double>().dot(
                  mesh.vertices[static_cast<std::size_t>(t[1])].cast<double>().cross(mesh.vertices[static_cast<std::size_t>(t[2])].cast<double>())) / 6.0;
  return volume;
}

double area(const TriangleMesh& mesh) {
  double total = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(t[0])].cast<double>();
    total += 0.5 * (mesh.vertices[static_cast<std::size_t>(t[1])].cast<double>() - a)
                       .cross(mesh.vertices[static_cast<std::size_t>(t[2])].cast<double>() - a).norm();
  }
  return total;
}

ScalarGrid make_grid(const Eigen::Vector3i& n, const Eigen::Vector3f& origin, float spacing) {
  ScalarGrid grid;
  grid.lattice.num_points = n;
  grid.lattice.origin = origin;
  grid.lattice.spacing = Eigen::Vector3f::Constant(spacing);
  grid.values.assign(static_cast<std::size_t>(grid.lattice.num_samples()), 0.0f);
  return grid;
}

TEST(MarchingCubes, SingleInsideSampleGivesAnOutwardOctahedron) {
  ScalarGrid grid = make_grid({3, 3, 3}, Eigen::Vector3f::Zero(), 1.0f);
  grid.at(1, 1, 1) = 1.0f;
  const TriangleMesh mesh = marching_cubes(grid, 0.5f);
  ASSERT_EQ(mesh.num_vertices(), 6u);
  ASSERT_EQ(mesh.num_triangles(), 8u);
  EXPECT_TRUE(closed_and_oriented(mesh));
  for (const Eigen::Vector3f& v : mesh.vertices)  // 1e-6: float interpolation at t = 0.5 is exact
    EXPECT_NEAR((v - Eigen::Vector3f::Ones()).norm(), 0.5f, 1e-6f);
  for (int t = 0; t < 8; ++t) {  // normals point away from the inside sample (toward lower values)
    const Eigen::Vector3i& tri = mesh.triangles[static_cast<std::size_t>(t)];
    const Eigen::Vector3f centroid = (mesh.vertices[static_cast<std::size_t>(tri[0])] + mesh.vertices[static_cast<std::size_t>(tri[1])] +
                                      mesh.vertices[static_cast<std::size_t>(tri[2])]) / 3.0f;
    EXPECT_GT(mesh.triangle_normal(t).dot(centroid - Eigen::Vector3f::Ones()), 0.0f);
  }
  // 1e-6: exact octahedron volume 4/3 * 0.5^3 in float.
  EXPECT_NEAR(signed_volume(mesh), 4.0 / 3.0 * 0.125, 1e-6);
}

TEST(MarchingCubes, LinearFieldIsInterpolatedExactly) {
  ScalarGrid grid = make_grid({5, 4, 3}, Eigen::Vector3f(-1.0f, 0.0f, 0.0f), 0.5f);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) grid.at(i, j, k) = grid.lattice.point(i, j, k).x() + 0.1f * grid.lattice.point(i, j, k).y();
  const TriangleMesh mesh = marching_cubes(grid, 0.3f);
  ASSERT_FALSE(mesh.empty());
  for (const Eigen::Vector3f& v : mesh.vertices)  // 1e-5: float rounding of a linear interpolation
    EXPECT_NEAR(v.x() + 0.1f * v.y(), 0.3f, 1e-5f);
  for (int t = 0; t < static_cast<int>(mesh.num_triangles()); ++t)  // facing decreasing values (-x)
    EXPECT_LT(mesh.triangle_normal(t).x(), 0.0f);
}

// Every one of the 256 cases appears in random fields; a closed boundary (all samples outside
// on the lattice faces) must give a closed, consistently oriented surface whatever the cases,
// which checks that neighbouring cells agree on every face.
TEST(MarchingCubes, RandomFieldsGiveClosedOrientedSurfaces) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  for (int trial = 0; trial < 20; ++trial) {
    ScalarGrid grid = make_grid({12, 11, 10}, Eigen::Vector3f::Zero(), 1.0f);
    for (int k = 0; k < 10; ++k)
      for (int j = 0; j < 11; ++j)
        for (int i = 0; i < 12; ++i) {
          const bool border = i == 0 || j == 0 || k == 0 || i == 11 || j == 10 || k == 9;
          grid.at(i, j, k) = border ? -1.0f : value(rng);
        }
    const TriangleMesh mesh = marching_cubes(grid, 0.0f);
    ASSERT_FALSE(mesh.empty());
    ASSERT_TRUE(closed_and_oriented(mesh)) << "trial " << trial;
    EXPECT_GT(signed_volume(mesh), 0.0) << "trial " << trial;  // inside enclosed: positive volume
  }
}

TEST(MarchingCubes, SphereIsClosedAccurateAndOutward) {
  const float radius = 0.7f, spacing = 1.0f / 32.0f;  // r = 22.4 cells
  ScalarGrid grid = make_grid({49, 49, 49}, Eigen::Vector3f::Constant(-0.75f), spacing);
  for (int k = 0; k < 49; ++k)
    for (int j = 0; j < 49; ++j)
      for (int i = 0; i < 49; ++i) grid.at(i, j, k) = radius - grid.lattice.point(i, j, k).norm();  // signed distance
  const TriangleMesh mesh = marching_cubes(grid, 0.0f);
  ASSERT_TRUE(closed_and_oriented(mesh));
  EXPECT_EQ(euler_characteristic(mesh), 2);
  double worst = 0.0;
  for (const Eigen::Vector3f& v : mesh.vertices) worst = std::max(worst, std::abs(static_cast<double>(v.norm() - radius)));
  // A chord of the sphere along a lattice edge (length h) sags by at most h^2 / (8 r) = 1/180 cell.
  EXPECT_LT(worst, 0.01 * static_cast<double>(spacing));
  const double pi = std::numbers::pi;
  const double r = radius;
  // 1%: an inscribed polyhedron at 22 cells per radius loses well under 1% of area and volume.
  EXPECT_NEAR(area(mesh), 4.0 * pi * r * r, 0.01 * 4.0 * pi * r * r);
  EXPECT_NEAR(signed_volume(mesh), 4.0 / 3.0 * pi * r * r * r, 0.01 * 4.0 / 3.0 * pi * r * r * r);
}

TEST(MarchingCubes, StreamsLayersInOrderOnce) {
  SampleLattice lattice;
  lattice.num_points = {4, 5, 6};
  std::vector<int> calls;
  const TriangleMesh mesh = marching_cubes(lattice, 0.5f, [&](int k, std::span<float> values) {
    calls.push_back(k);
    EXPECT_EQ(values.size(), 20u);
    for (float& v : values) v = k == 2 ? 1.0f : 0.0f;  // a slab: two planes facing -z and +z
  });
  EXPECT_EQ(calls, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  ASSERT_EQ(mesh.num_triangles(), 2u * 2u * 3u * 4u);  // 3 x 4 cells, two triangles each, two planes
  for (const Eigen::Vector3f& v : mesh.vertices) EXPECT_NEAR(std::abs(v.z() - 2.0f), 0.5f, 1e-6f);  // 1e-6: t = 0.5 exact
}

}  // namespace
}  // namespace adf
