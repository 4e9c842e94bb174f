#include "adf/geometry/triangle_mesh.h"

#include <string>

#include "adf/core/error.h"

namespace adf {

Eigen::AlignedBox3f TriangleMesh::bounds() const {
  Eigen::AlignedBox3f box;  // empty
  for (const Eigen::Vector3f& v : vertices) box.extend(v);
  return box;
}

Eigen::Vector3f TriangleMesh::triangle_normal(int index) const {
  const Eigen::Vector3i& tri = triangles[static_cast<std::size_t>(index)];
  const Eigen::Vector3f& v0 = vertices[static_cast<std::size_t>(tri[0])];
  const Eigen::Vector3f n = (vertices[static_cast<std::size_t>(tri[1])] - v0)
                                .cross(vertices[static_cast<std::size_t>(tri[2])] - v0);
  const float length = n.norm();
  return length > 0.0f ? Eigen::Vector3f(n / length) : Eigen::Vector3f::Zero();
}

void TriangleMesh::append(const TriangleMesh& other) {
  const bool this_empty = vertices.empty();
  ADF_CHECK(this_empty || other.vertices.empty() || has_colors() == other.has_colors(),
            "TriangleMesh::append: one mesh has vertex colours and the other has none");
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  if (other.has_colors()) colors.insert(colors.end(), other.colors.begin(), other.colors.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const Eigen::Vector3i& tri : other.triangles) triangles.push_back(tri + Eigen::Vector3i::Constant(offset));
}

void TriangleMesh::check_valid() const {
  ADF_CHECK(colors.empty() || colors.size() == vertices.size(),
            "TriangleMesh: " + std::to_string(colors.size()) + " colours for " +
                std::to_string(vertices.size()) + " vertices");
  const int n = static_cast<int>(vertices.size());
  for (const Eigen::Vector3i& tri : triangles)
    ADF_CHECK(tri.minCoeff() >= 0 && tri.maxCoeff() < n, "TriangleMesh: vertex index out of range");
}

}  // namespace adf
