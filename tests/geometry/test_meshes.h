#pragma once
// Meshes for the geometry tests (built here: the synth stage sits above geometry).
#include <cmath>
#include <numbers>
#include <random>

#include "adf/geometry/triangle_mesh.h"

namespace adf::test {

// A closed UV sphere with outward-facing triangles.
inline TriangleMesh make_uv_sphere(const Eigen::Vector3f& center, float radius, int rings, int segments) {
  TriangleMesh mesh;
  const float pi = std::numbers::pi_v<float>;
  mesh.vertices.push_back(center + Eigen::Vector3f(0, 0, radius));
  for (int r = 1; r < rings; ++r) {
    const float theta = pi * static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s < segments; ++s) {
      const float phi = 2.0f * pi * static_cast<float>(s) / static_cast<float>(segments);
      mesh.vertices.push_back(center + radius * Eigen::Vector3f(std::sin(theta) * std::cos(phi),
                                                                std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  mesh.vertices.push_back(center + Eigen::Vector3f(0, 0, -radius));
  const int south = static_cast<int>(mesh.vertices.size()) - 1;
  auto ring_vertex = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) mesh.triangles.emplace_back(0, ring_vertex(1, s), ring_vertex(1, s + 1));
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = ring_vertex(r, s), b = ring_vertex(r, s + 1), c = ring_vertex(r + 1, s), d = ring_vertex(r + 1, s + 1);
      mesh.triangles.emplace_back(a, c, d);
      mesh.triangles.emplace_back(a, d, b);
    }
  for (int s = 0; s < segments; ++s)
    mesh.triangles.emplace_back(south, ring_vertex(rings - 1, s + 1), ring_vertex(rings - 1, s));
  return mesh;
}

// `count` independent random triangles (a soup) inside [-1, 1]^3.
inline TriangleMesh make_random_soup(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
  std::uniform_real_distribution<float> offset(-0.3f, 0.3f);
  TriangleMesh mesh;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3f c(coord(rng), coord(rng), coord(rng));
    for (int k = 0; k < 3; ++k) mesh.vertices.push_back(c + Eigen::Vector3f(offset(rng), offset(rng), offset(rng)));
    mesh.triangles.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
  }
  return mesh;
}

inline Eigen::Vector3f random_unit(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  Eigen::Vector3f d;
  do d = Eigen::Vector3f(n(rng), n(rng), n(rng));
  while (d.norm() < 1e-3f);
  return d.normalized();
}

}  // namespace adf::test
