#include "adf/geometry/mesh_cleanup.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "adf/core/error.h"
#include "adf/geometry/marching_cubes.h"
#include "adf/geometry/mesh_decimate.h"

namespace adf {
namespace {

struct Ball {
  Eigen::Vector3f center;
  float radius;
};

// Signed distance to the union of the balls, sampled on [-1, 1]^3 with `cells` cells per side,
// through marching cubes at 0: one closed sphere per ball.
TriangleMesh balls_mesh(const std::vector<Ball>& balls, int cells) {
  ScalarGrid grid;
  grid.lattice.num_points = Eigen::Vector3i::Constant(cells + 1);
  grid.lattice.origin = Eigen::Vector3f::Constant(-1.0f);
  grid.lattice.spacing = Eigen::Vector3f::Constant(2.0f / static_cast<float>(cells));
  grid.values.resize(static_cast<std::size_t>(grid.lattice.num_samples()));
  for (int k = 0; k <= cells; ++k)
    for (int j = 0; j <= cells; ++j)
      for (int i = 0; i <= cells; ++i) {
        float value = -1e9f;
        for (const Ball& b : balls) value = std::max(value, b.radius - (grid.lattice.point(i, j, k) - b.center).norm());
        grid.at(i, j, k) = value;
      }
  return marching_cubes(grid, 0.0f);
}

// Face counts of the edge-connected pieces, largest first (plain union-find reference).
std::vector<std::size_t> piece_sizes(const TriangleMesh& mesh) {
  std::vector<int> parent(mesh.num_triangles());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int f) {
    while (parent[static_cast<std::size_t>(f)] != f) f = parent[static_cast<std::size_t>(f)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(f)])];
    return f;
  };
  std::map<std::pair<int, int>, int> edge_face;
  for (int f = 0; f < static_cast<int>(mesh.num_triangles()); ++f) {
    const Eigen::Vector3i& t = mesh.triangles[static_cast<std::size_t>(f)];
    for (int c = 0; c < 3; ++c) {
      const std::pair<int, int> edge = std::minmax(t[c], t[(c + 1) % 3]);
      const auto [it, inserted] = edge_face.emplace(edge, f);
      if (!inserted) parent[static_cast<std::size_t>(find(f))] = find(it->second);
    }
  }
  std::map<int, std::size_t> sizes;
  for (int f = 0; f < static_cast<int>(mesh.num_triangles()); ++f) ++sizes[find(f)];
  std::vector<std::size_t> out;
  for (const auto& [root, size] : sizes) out.push_back(size);
  std::sort(out.rbegin(), out.rend());
  return out;
}

bool closed(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) ++directed[{t[c], t[(c + 1) % 3]}];
  for (const auto& [edge, count] : directed)
    if (count != 1 || directed.count({edge.second, edge.first}) == 0) return false;
  return true;
}

const std::vector<Ball> kTwoBallsAndFloater = {
    {{-0.4f, 0.0f, 0.0f}, 0.45f}, {{0.5f, 0.1f, 0.0f}, 0.3f}, {{0.5f, -0.7f, 0.6f}, 0.05f}};

TEST(MeshCleanup, DropsTheFloaterAndKeepsBothSpheres) {
  const TriangleMesh raw = balls_mesh(kTwoBallsAndFloater, 64);
  const std::vector<std::size_t> raw_pieces = piece_sizes(raw);
  ASSERT_EQ(raw_pieces.size(), 3u);
  CleanupStats stats;
  const TriangleMesh clean = cleanup_mesh(raw, {}, &stats);
  const std::vector<std::size_t> pieces = piece_sizes(clean);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[0], raw_pieces[0]);
  EXPECT_EQ(pieces[1], raw_pieces[1]);
  EXPECT_EQ(stats.components_found, 3u);
  EXPECT_EQ(stats.components_removed, 1u);
  EXPECT_EQ(stats.faces_removed_with_components, raw_pieces[2]);
  EXPECT_TRUE(closed(clean));
  const Eigen::Vector3f floater = kTwoBallsAndFloater[2].center;
  for (const Eigen::Vector3f& v : clean.vertices) EXPECT_GT((v - floater).norm(), 0.2f);  // nothing left near it
}

TEST(MeshCleanup, KeepLargestAndZeroFraction) {
  const TriangleMesh raw = balls_mesh(kTwoBallsAndFloater, 48);
  CleanupOptions keep_one;
  keep_one.keep_largest = 1;
  EXPECT_EQ(piece_sizes(cleanup_mesh(raw, keep_one)).size(), 1u);
  CleanupOptions keep_all;
  keep_all.min_component_fraction = 0.0;
  EXPECT_EQ(cleanup_mesh(raw, keep_all).num_triangles(), raw.num_triangles());
}

// An octahedron with edge 0-2 split at a new vertex placed exactly on vertex 0: two needle
// triangles of zero area and one repeated-index triangle.
TEST(MeshCleanup, RemovesDegenerateTrianglesKeepingTheSurfaceClosed) {
  TriangleMesh mesh;
  mesh.vertices = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 0, 0}};
  // Outward faces of the octahedron; faces (0,1,4)... around the top and bottom.
  std::vector<Eigen::Vector3i> octahedron = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4},
                                             {1, 0, 5}, {2, 1, 5}, {3, 2, 5}, {0, 3, 5}};
  mesh.triangles = octahedron;
  ASSERT_TRUE(closed(mesh));
  // Split edge 0-1 (faces (0,1,4) and (1,0,5)) at vertex 6, which coincides with vertex 0.
  mesh.triangles[0] = {0, 6, 4};
  mesh.triangles.push_back({6, 1, 4});
  mesh.triangles[4] = {1, 6, 5};
  mesh.triangles.push_back({6, 0, 5});
  mesh.triangles.push_back({2, 2, 3});
  mesh.colors.assign(mesh.vertices.size(), Eigen::Vector3f(0.25f, 0.5f, 0.75f));
  ASSERT_TRUE(closed(TriangleMesh{mesh.vertices, {mesh.triangles.begin(), mesh.triangles.end() - 1}, {}}));

  CleanupStats stats;
  const TriangleMesh clean = cleanup_mesh(mesh, {}, &stats);
  EXPECT_EQ(stats.degenerate_faces_removed, 3u);
  EXPECT_EQ(clean.num_triangles(), 8u);
  EXPECT_EQ(clean.num_vertices(), 6u);
  EXPECT_TRUE(closed(clean));
  ASSERT_TRUE(clean.has_colors());
  for (const Eigen::Vector3f& c : clean.colors) EXPECT_EQ(c, Eigen::Vector3f(0.25f, 0.5f, 0.75f));
  for (int t = 0; t < 8; ++t) EXPECT_GT(clean.triangle_normal(t).norm(), 0.5f);  // no zero-area face left
}

TEST(MeshCleanup, ColoursFollowTheirVertices) {
  TriangleMesh raw = balls_mesh(kTwoBallsAndFloater, 40);
  for (const Eigen::Vector3f& v : raw.vertices) raw.colors.push_back((v + Eigen::Vector3f::Ones()) / 2.0f);
  const TriangleMesh clean = cleanup_mesh(raw);
  ASSERT_TRUE(clean.has_colors());
  for (std::size_t v = 0; v < clean.num_vertices(); ++v)
    EXPECT_EQ(clean.colors[v], ((clean.vertices[v] + Eigen::Vector3f::Ones()) / 2.0f).eval());
}

TEST(MeshCleanup, OptionsAreChecked) {
  CleanupOptions bad;
  bad.min_component_fraction = 1.5;
  EXPECT_THROW(bad.check(), InputError);
  bad = {};
  bad.keep_largest = -1;
  EXPECT_THROW(bad.check(), InputError);
}

TEST(MeshDecimate, ReachesTheTargetAndStaysOnTheSurface) {
  const Ball ball{{0.05f, -0.02f, 0.03f}, 0.8f};
  const TriangleMesh raw = balls_mesh({ball}, 64);  // ~ 20k faces
  DecimateOptions options;
  options.target_faces = raw.num_triangles() / 8;
  const TriangleMesh decimated = decimate_mesh(raw, options);
  // A collapse removes two faces of a closed mesh: the target is met exactly or missed by one.
  EXPECT_LE(decimated.num_triangles(), options.target_faces);
  EXPECT_GE(decimated.num_triangles() + 2, options.target_faces);
  EXPECT_TRUE(closed(decimated));
  EXPECT_EQ(piece_sizes(decimated).size(), 1u);
  const float cell = 2.0f / 64.0f;
  for (const Eigen::Vector3i& t : decimated.triangles) {
    const Eigen::Vector3f centroid = (decimated.vertices[static_cast<std::size_t>(t[0])] + decimated.vertices[static_cast<std::size_t>(t[1])] +
                                      decimated.vertices[static_cast<std::size_t>(t[2])]) / 3.0f;
    // One cell: triangles 8x larger than the lattice's (edges ~3 cells) on a sphere of radius
    // 26 cells sag by ~ (3 cells)^2 / (8 r) < 0.1 cell; one cell leaves room for the quadric's choices.
    EXPECT_LT(std::abs((centroid - ball.center).norm() - ball.radius), cell);
  }
  options.target_faces = raw.num_triangles() * 2;  // nothing to do
  EXPECT_EQ(decimate_mesh(raw, options).num_triangles(), raw.num_triangles());
}

TEST(MeshDecimate, OptionsAreChecked) {
  EXPECT_THROW(DecimateOptions{}.check(), InputError);  // no target
  DecimateOptions bad;
  bad.target_faces = 10;
  bad.max_normal_deviation_deg = 0.0;
  EXPECT_THROW(bad.check(), InputError);
}

}  // namespace
}  // namespace adf
