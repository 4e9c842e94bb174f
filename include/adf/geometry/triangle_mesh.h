#pragma once
// An indexed triangle mesh in some frame (the owner says which; synth meshes are in the world
// frame), optionally with per-vertex colours in [0, 1].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace adf {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  // vertex indices, counter-clockwise seen from the front
  std::vector<Eigen::Vector3f> colors;     // empty, or one RGB in [0, 1] per vertex

  std::size_t num_vertices() const { return vertices.size(); }
  std::size_t num_triangles() const { return triangles.size(); }
  bool has_colors() const { return !colors.empty(); }
  bool empty() const { return triangles.empty(); }

  // Axis-aligned bounds of the vertices (an empty box when there are none).
  Eigen::AlignedBox3f bounds() const;

  // Unit normal of triangle `index`, normalize((v1 - v0) x (v2 - v0)) (zero when degenerate).
  Eigen::Vector3f triangle_normal(int index) const;

  // Appends `other`, offsetting its indices. Colours are kept when both meshes have them (or
  // this one is empty); appending a coloured mesh to an uncoloured one is a broken invariant.
  void append(const TriangleMesh& other);

  // ADF_CHECKs that indices are in range and colours, when present, match the vertex count.
  void check_valid() const;
};

}  // namespace adf
