#pragma once
// Marching cubes on a regular lattice of scalar samples, streamed one z-layer at a time so that
// memory stays O(nx * ny) however many layers there are.
//
// Conventions:
//  - A sample is "inside" when value > iso (density above the threshold), "outside" otherwise
//    (NaN counts as outside). The surface separates the two.
//  - Vertices sit on lattice edges with one inside and one outside end, placed by linear
//    interpolation of the two values; each lattice edge gives at most one vertex, shared by the
//    (up to four) cells around it. The interpolation parameter is clamped to
//    [kMinEdgeFraction, 1 - kMinEdgeFraction] so that no two vertices coincide (no zero-length
//    edges when a sample equals iso exactly).
//  - Triangles are counter-clockwise seen from outside: normals, (v1 - v0) x (v2 - v0), point
//    from inside to outside, i.e. toward decreasing value.
//  - The case table is generated from one rule on each cube face, so neighbouring cells always
//    agree: on a face whose two inside corners are diagonal, the inside corners are separated
//    (the inside is connected through lattice edges only). A surface that stays away from the
//    lattice boundary therefore comes out closed, with every edge shared by exactly two
//    oppositely oriented triangles (watertight, edge-manifold, consistently oriented).
//    Surfaces reaching the lattice boundary are cut open there. Each cell's contour loop is
//    fanned from a vertex chosen so that no fan diagonal lies in a cube face; the rare loop
//    with no such vertex gets an extra vertex at the mean of its own, inside the cell.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

inline constexpr float kMinEdgeFraction = 1e-3f;

// Sample (i, j, k) sits at origin + (i, j, k) .* spacing, in the caller's frame.
struct SampleLattice {
  Eigen::Vector3i num_points = Eigen::Vector3i::Constant(2);  // samples per axis, each >= 2
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f spacing = Eigen::Vector3f::Ones();  // each > 0

  Eigen::Vector3f point(int i, int j, int k) const {
    return origin + Eigen::Vector3f(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k))
                        .cwiseProduct(spacing);
  }
  std::int64_t points_per_layer() const { return std::int64_t{num_points.x()} * num_points.y(); }
  std::int64_t num_samples() const { return points_per_layer() * num_points.z(); }
};

// Fills the samples of layer k: values[i + nx * j] for sample (i, j, k). marching_cubes() calls
// it once per layer, k = 0, 1, ..., nz - 1 in order, from the calling thread.
using LayerFn = std::function<void(int k, std::span<float> values)>;

// A whole lattice of samples in memory, values[i + nx * (j + ny * k)].
struct ScalarGrid {
  SampleLattice lattice;
  std::vector<float> values;

  float& at(int i, int j, int k) { return values[index(i, j, k)]; }
  float at(int i, int j, int k) const { return values[index(i, j, k)]; }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i + std::int64_t{lattice.num_points.x()} *
                                            (j + std::int64_t{lattice.num_points.y()} * k));
  }
};

// The iso-surface {value = iso} of the samples produced by fill_layer (no colours).
TriangleMesh marching_cubes(const SampleLattice& lattice, float iso, const LayerFn& fill_layer);

// The same on a grid held in memory (values.size() must match the lattice).
TriangleMesh marching_cubes(const ScalarGrid& grid, float iso);

}  // namespace adf
