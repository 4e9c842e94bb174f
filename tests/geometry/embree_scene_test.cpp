#include "adf/geometry/embree_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "adf/core/parallel.h"
#include "adf/geometry/ray_triangle.h"
#include "geometry/test_meshes.h"

namespace adf {
namespace {

// Float (Embree) and double (reference) may disagree on rays that graze a triangle edge; such
// rays are excused when the barycentric distance to an edge is below this. 1e-4: a few float
// ulps of the coordinates (|x| <= 2) relative to triangle sizes of ~0.1 .. 0.5.
constexpr double kEdgeBand = 1e-4;

double edge_distance(double u, double v) { return std::min({u, v, 1.0 - u - v}); }

struct Comparison {
  int compared = 0;
  int excused = 0;
};

// Compares Embree's first hit with brute force for `rays`; returns the counts.
Comparison compare_with_brute_force(const TriangleMesh& mesh, const EmbreeScene& scene, const std::vector<MeshRay>& rays) {
  Comparison result;
  for (const MeshRay& ray : rays) {
    const Hit hit = scene.intersect(ray.origin, ray.direction, ray.t_near, ray.t_far);
    const BruteForceHit ref = intersect_brute_force(mesh, ray.origin.cast<double>(), ray.direction.cast<double>(),
                                                    ray.t_near, ray.t_far);
    ++result.compared;
    const bool near_edge = (ref.prim_id >= 0 && edge_distance(ref.u, ref.v) < kEdgeBand) ||
                           (hit.hit() && edge_distance(hit.u, hit.v) < kEdgeBand);
    if (hit.hit() != (ref.prim_id >= 0) || (hit.hit() && hit.prim_id != ref.prim_id)) {
      if (near_edge) {
        ++result.excused;
        continue;
      }
      ADD_FAILURE() << "Embree prim " << hit.prim_id << " t " << hit.t << ", brute force prim " << ref.prim_id
                    << " t " << ref.t;
      continue;
    }
    if (!hit.hit()) continue;
    // 2e-5 relative: float32 ray/triangle arithmetic on coordinates of magnitude <= ~3.
    EXPECT_NEAR(hit.t, ref.t, 2e-5 * std::max(1.0, ref.t));
    EXPECT_NEAR(hit.u, ref.u, 1e-3);  // 1e-3: float barycentrics of small triangles
    EXPECT_NEAR(hit.v, ref.v, 1e-3);
    EXPECT_NEAR(hit.normal.norm(), 1.0f, 1e-5f);  // 1e-5: float normalisation
  }
  return result;
}

std::vector<MeshRay> random_rays(int count, std::uint32_t seed, float origin_extent) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-origin_extent, origin_extent);
  std::uniform_real_distribution<float> length(0.5f, 2.0f);
  std::vector<MeshRay> rays(static_cast<std::size_t>(count));
  for (MeshRay& ray : rays) {
    ray.origin = Eigen::Vector3f(coord(rng), coord(rng), coord(rng));
    ray.direction = test::random_unit(rng) * length(rng);  // non-unit on purpose
  }
  return rays;
}

TEST(EmbreeScene, FirstHitMatchesBruteForceOnRandomSoup) {
  const TriangleMesh mesh = test::make_random_soup(300, 7);
  const EmbreeScene scene(mesh);
  EXPECT_EQ(scene.num_triangles(), 300);
  const Comparison c = compare_with_brute_force(mesh, scene, random_rays(3000, 11, 1.5f));
  EXPECT_EQ(c.compared, 3000);
  EXPECT_LE(c.excused, 3);  // grazing rays are rare: a handful at most
}

TEST(EmbreeScene, FirstHitMatchesBruteForceOnSphere) {
  const TriangleMesh mesh = test::make_uv_sphere({0.2f, -0.1f, 0.3f}, 1.0f, 24, 48);
  const EmbreeScene scene(mesh);
  // From inside the closed sphere every ray must hit (the mesh is watertight).
  const std::vector<MeshRay> inside = random_rays(2000, 13, 0.4f);
  for (const MeshRay& ray : inside) {
    const Hit hit = scene.intersect(ray.origin + Eigen::Vector3f(0.2f, -0.1f, 0.3f), ray.direction);
    ASSERT_TRUE(hit.hit());
    // The normal is outward, so it faces along the ray from inside.
    EXPECT_GT(hit.normal.dot(ray.direction), 0.0f);
  }
  const Comparison c = compare_with_brute_force(mesh, scene, random_rays(2000, 17, 2.0f));
  EXPECT_LE(c.excused, 3);  // grazing rays are rare: a handful at most
}

TEST(EmbreeScene, RespectsRayInterval) {
  const TriangleMesh mesh = test::make_uv_sphere({0, 0, 0}, 1.0f, 16, 32);
  const EmbreeScene scene(mesh);
  const Eigen::Vector3f origin(0, 0, -3), dir(0, 0, 1);
  EXPECT_NEAR(scene.intersect(origin, dir).t, 2.0f, 1e-5f);  // 1e-5: float, t ~ 2 (pole vertex is exact)
  EXPECT_NEAR(scene.intersect(origin, dir, 2.5f).t, 4.0f, 1e-5f);
  EXPECT_FALSE(scene.intersect(origin, dir, 0.0f, 1.5f).hit());
  EXPECT_TRUE(std::isinf(scene.intersect(origin, dir, 0.0f, 1.5f).t));
  EXPECT_FALSE(scene.intersect(origin, -dir).hit());
}

TEST(EmbreeScene, OcclusionAgreesWithBruteForce) {
  const TriangleMesh mesh = test::make_random_soup(300, 19);
  const EmbreeScene scene(mesh);
  std::vector<MeshRay> rays = random_rays(2000, 23, 1.5f);
  int checked = 0;
  for (MeshRay& ray : rays) {
    const BruteForceHit ref = intersect_brute_force(mesh, ray.origin.cast<double>(), ray.direction.cast<double>());
    if (ref.prim_id >= 0 && edge_distance(ref.u, ref.v) < kEdgeBand) continue;  // grazing, see kEdgeBand
    // Segments ending well before and well after the first hit.
    for (const double fraction : {0.5, 1.5}) {
      const float t_far = ref.prim_id >= 0 ? static_cast<float>(ref.t * fraction) : 10.0f;
      EXPECT_EQ(scene.occluded(ray.origin, ray.direction, 0.0f, t_far), ref.prim_id >= 0 && fraction > 1.0);
      ++checked;
    }
  }
  EXPECT_GT(checked, 3900);
}

TEST(EmbreeScene, BatchedQueriesEqualSingleQueries) {
  const TriangleMesh mesh = test::make_uv_sphere({0, 0, 0}, 1.0f, 20, 40);
  const EmbreeScene scene(mesh);
  // A coherent bundle (a small pinhole image) plus some incoherent rays; 1000 is not a
  // multiple of the internal batch size.
  std::vector<MeshRay> rays;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x)
      rays.push_back(MeshRay{{0, 0, -3}, {(x - 15) / 30.0f, (y - 15) / 30.0f, 1.0f}, 0.0f, 100.0f});
  const std::vector<MeshRay> extra = random_rays(100, 29, 2.0f);
  rays.insert(rays.end(), extra.begin(), extra.end());
  std::vector<Hit> hits(rays.size());
  scene.intersect(rays, hits);
  std::vector<std::uint8_t> occluded(rays.size());
  for (MeshRay& r : rays) r.t_far = 3.0f;
  scene.occluded(rays, occluded);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const MeshRay& r = rays[i];
    const Hit single = scene.intersect(r.origin, r.direction, r.t_near, 100.0f);
    ASSERT_EQ(hits[i].hit(), single.hit()) << "ray " << i;
    if (hits[i].prim_id != single.prim_id) {
      // A ray exactly through a shared edge (the grid has rays in the sphere's meridian planes)
      // hits both triangles; the kernels may pick either. Then both hits lie on an edge.
      EXPECT_LT(edge_distance(hits[i].u, hits[i].v), kEdgeBand) << "ray " << i;
      EXPECT_LT(edge_distance(single.u, single.v), kEdgeBand) << "ray " << i;
    }
    // 1e-6 relative: Embree's packet and single-ray kernels may round differently.
    if (single.hit()) {
      EXPECT_NEAR(hits[i].t, single.t, 1e-6f * std::max(1.0f, single.t)) << "ray " << i;
    }
    EXPECT_EQ(occluded[i] != 0, scene.occluded(r.origin, r.direction, r.t_near, r.t_far)) << "ray " << i;
  }
}

TEST(EmbreeScene, ConcurrentQueriesEqualSerialQueries) {
  const TriangleMesh mesh = test::make_random_soup(500, 31);
  const EmbreeScene scene(mesh);
  const std::vector<MeshRay> rays = random_rays(4000, 37, 1.5f);
  std::vector<Hit> serial(rays.size()), parallel(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) serial[i] = scene.intersect(rays[i].origin, rays[i].direction);
  parallel_for(0, static_cast<std::int64_t>(rays.size()), 16, [&](std::int64_t i) {
    const auto k = static_cast<std::size_t>(i);
    parallel[k] = scene.intersect(rays[k].origin, rays[k].direction);
  });
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(serial[i].prim_id, parallel[i].prim_id);
    EXPECT_EQ(serial[i].t, parallel[i].t);  // the same kernel on the same ray: bit-identical
  }
}

TEST(EmbreeScene, EmptyMeshMissesEverything) {
  const EmbreeScene scene(TriangleMesh{});
  EXPECT_FALSE(scene.intersect({0, 0, 0}, {0, 0, 1}).hit());
  EXPECT_FALSE(scene.occluded({0, 0, 0}, {0, 0, 1}));
}

TEST(RayTriangle, MollerTrumboreKnownHit) {
  const auto hit = intersect_ray_triangle({0.25, 0.25, -1}, {0, 0, 2}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.0, 10.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 0.5, 1e-12);  // 1e-12: double arithmetic on exact inputs
  EXPECT_NEAR(hit->u, 0.25, 1e-12);
  EXPECT_NEAR(hit->v, 0.25, 1e-12);
  EXPECT_FALSE(intersect_ray_triangle({0.75, 0.75, -1}, {0, 0, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.0, 10.0));
  EXPECT_FALSE(intersect_ray_triangle({0.25, 0.25, -1}, {0, 0, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.0, 0.5));
}

}  // namespace
}  // namespace adf
