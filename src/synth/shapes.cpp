#include "adf/synth/shapes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace adf {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// A grid of nu x nv cells spanning origin + [0, 1] edge_u + [0, 1] edge_v, facing edge_u x edge_v.
void add_grid(ShapeMesh& shape, const Eigen::Vector3f& origin, const Eigen::Vector3f& edge_u,
              const Eigen::Vector3f& edge_v, int nu, int nv) {
  const Eigen::Vector3f normal = edge_u.cross(edge_v).normalized();
  const int first = static_cast<int>(shape.mesh.vertices.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      shape.mesh.vertices.push_back(origin + edge_u * (static_cast<float>(i) / static_cast<float>(nu)) +
                                    edge_v * (static_cast<float>(j) / static_cast<float>(nv)));
      shape.normals.push_back(normal);
    }
  auto index = [&](int i, int j) { return first + j * (nu + 1) + i; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = index(i, j), b = index(i + 1, j), c = index(i, j + 1), d = index(i + 1, j + 1);
      shape.mesh.triangles.emplace_back(a, b, d);
      shape.mesh.triangles.emplace_back(a, d, c);
    }
}

int cells(float length, float cell) { return std::max(1, static_cast<int>(std::ceil(length / cell))); }

}  // namespace

void ShapeMesh::append(const ShapeMesh& other) {
  mesh.append(other.mesh);
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
}

void ShapeMesh::transform(const Rigid3d& to_from_local) {
  const Eigen::Matrix3f r = to_from_local.rotation.cast<float>();
  const Eigen::Vector3f t = to_from_local.translation.cast<float>();
  for (Eigen::Vector3f& v : mesh.vertices) v = r * v + t;
  for (Eigen::Vector3f& n : normals) n = (r * n).normalized();
}

ShapeMesh make_sphere(float radius, int rings, int segments) {
  ShapeMesh s;
  auto add = [&](const Eigen::Vector3f& n) {
    s.mesh.vertices.push_back(radius * n);
    s.normals.push_back(n);
  };
  add({0, 0, 1});
  for (int r = 1; r < rings; ++r) {
    const float theta = kPi * static_cast<float>(r) / static_cast<float>(rings);
    for (int c = 0; c < segments; ++c) {
      const float phi = 2.0f * kPi * static_cast<float>(c) / static_cast<float>(segments);
      add({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
    }
  }
  add({0, 0, -1});
  const int south = static_cast<int>(s.mesh.vertices.size()) - 1;
  auto ring = [&](int r, int c) { return 1 + (r - 1) * segments + (c % segments); };
  for (int c = 0; c < segments; ++c) s.mesh.triangles.emplace_back(0, ring(1, c), ring(1, c + 1));
  // Rows run from north to south: (a, d, e) and (a, e, b) face outwards.
  for (int r = 1; r + 1 < rings; ++r)
    for (int c = 0; c < segments; ++c) {
      const int a = ring(r, c), b = ring(r, c + 1), d = ring(r + 1, c), e = ring(r + 1, c + 1);
      s.mesh.triangles.emplace_back(a, d, e);
      s.mesh.triangles.emplace_back(a, e, b);
    }
  for (int c = 0; c < segments; ++c) s.mesh.triangles.emplace_back(south, ring(rings - 1, c + 1), ring(rings - 1, c));
  return s;
}

ShapeMesh make_box(const Eigen::Vector3f& h, float cell) {
  ShapeMesh s;
  const Eigen::Vector3f size = 2.0f * h;
  const int nx = cells(size.x(), cell), ny = cells(size.y(), cell), nz = cells(size.z(), cell);
  const Eigen::Vector3f ex(size.x(), 0, 0), ey(0, size.y(), 0), ez(0, 0, size.z());
  const Eigen::Vector3f lo = -h;
  add_grid(s, lo, ey, ex, ny, nx);                    // z min, facing -z
  add_grid(s, lo + ez, ex, ey, nx, ny);               // z max, facing +z
  add_grid(s, lo, ez, ey, nz, ny);                    // x min, facing -x
  add_grid(s, lo + ex, ey, ez, ny, nz);               // x max, facing +x
  add_grid(s, lo, ex, ez, nx, nz);                    // y min, facing -y
  add_grid(s, lo + ey, ez, ex, nz, nx);               // y max, facing +y
  return s;
}

ShapeMesh make_cylinder(float radius, float height, int segments, int stacks) {
  ShapeMesh s;
  // Side: rows from top (z = height) to bottom so that (a, b, e) faces outwards.
  for (int r = 0; r <= stacks; ++r) {
    const float z = height * (1.0f - static_cast<float>(r) / static_cast<float>(stacks));
    for (int c = 0; c < segments; ++c) {
      const float phi = 2.0f * kPi * static_cast<float>(c) / static_cast<float>(segments);
      const Eigen::Vector3f n(std::cos(phi), std::sin(phi), 0.0f);
      s.mesh.vertices.push_back(Eigen::Vector3f(radius * n.x(), radius * n.y(), z));
      s.normals.push_back(n);
    }
  }
  for (int r = 0; r < stacks; ++r)
    for (int c = 0; c < segments; ++c) {
      const int a = r * segments + c, b = r * segments + (c + 1) % segments;
      const int d = (r + 1) * segments + c, e = (r + 1) * segments + (c + 1) % segments;
      s.mesh.triangles.emplace_back(a, d, e);
      s.mesh.triangles.emplace_back(a, e, b);
    }
  // Caps: concentric rings around a centre vertex, flat normals.
  const int cap_rings = std::max(2, segments / 16);
  for (const bool top : {true, false}) {
    const int first = static_cast<int>(s.mesh.vertices.size());
    const Eigen::Vector3f n(0, 0, top ? 1.0f : -1.0f);
    const float z = top ? height : 0.0f;
    s.mesh.vertices.emplace_back(0.0f, 0.0f, z);
    s.normals.push_back(n);
    for (int r = 1; r <= cap_rings; ++r) {
      const float rr = radius * static_cast<float>(r) / static_cast<float>(cap_rings);
      for (int c = 0; c < segments; ++c) {
        const float phi = 2.0f * kPi * static_cast<float>(c) / static_cast<float>(segments);
        s.mesh.vertices.emplace_back(rr * std::cos(phi), rr * std::sin(phi), z);
        s.normals.push_back(n);
      }
    }
    auto ring = [&](int r, int c) { return first + 1 + (r - 1) * segments + (c % segments); };
    for (int c = 0; c < segments; ++c) {
      if (top)
        s.mesh.triangles.emplace_back(first, ring(1, c), ring(1, c + 1));
      else
        s.mesh.triangles.emplace_back(first, ring(1, c + 1), ring(1, c));
    }
    for (int r = 1; r < cap_rings; ++r)
      for (int c = 0; c < segments; ++c) {
        const int a = ring(r, c), b = ring(r, c + 1), d = ring(r + 1, c), e = ring(r + 1, c + 1);
        if (top) {
          s.mesh.triangles.emplace_back(a, d, e);
          s.mesh.triangles.emplace_back(a, e, b);
        } else {
          s.mesh.triangles.emplace_back(a, e, d);
          s.mesh.triangles.emplace_back(a, b, e);
        }
      }
  }
  return s;
}

ShapeMesh make_torus(float major_radius, float minor_radius, int major_segments, int minor_segments) {
  ShapeMesh s;
  // Rows: around the tube (minor angle psi), columns: around the ring (major angle phi).
  for (int r = 0; r < minor_segments; ++r) {
    const float psi = 2.0f * kPi * static_cast<float>(r) / static_cast<float>(minor_segments);
    for (int c = 0; c < major_segments; ++c) {
      const float phi = 2.0f * kPi * static_cast<float>(c) / static_cast<float>(major_segments);
      const Eigen::Vector3f n(std::cos(psi) * std::cos(phi), std::cos(psi) * std::sin(phi), std::sin(psi));
      const Eigen::Vector3f ring_center(major_radius * std::cos(phi), major_radius * std::sin(phi), 0.0f);
      s.mesh.vertices.push_back(ring_center + minor_radius * n);
      s.normals.push_back(n);
    }
  }
  // Wrap rows too: psi increases upward on the outside, phi counter-clockwise; (a, b, e) with
  // b = next phi and e = next phi and psi faces outwards.
  for (int r = 0; r < minor_segments; ++r)
    for (int c = 0; c < major_segments; ++c) {
      const int r1 = (r + 1) % minor_segments, c1 = (c + 1) % major_segments;
      const int a = r * major_segments + c, b = r * major_segments + c1;
      const int d = r1 * major_segments + c, e = r1 * major_segments + c1;
      s.mesh.triangles.emplace_back(a, b, e);
      s.mesh.triangles.emplace_back(a, e, d);
    }
  return s;
}

ShapeMesh make_room(const Eigen::Vector3f& min, const Eigen::Vector3f& max, float cell, float overlap,
                    std::vector<int>& part_of_vertex) {
  ShapeMesh s;
  const Eigen::Vector3f lo = min - Eigen::Vector3f::Constant(overlap);
  const Eigen::Vector3f size = max - min + Eigen::Vector3f::Constant(2.0f * overlap);
  const Eigen::Vector3f ex(size.x(), 0, 0), ey(0, size.y(), 0), ez(0, 0, size.z());
  const int nx = cells(size.x(), cell), ny = cells(size.y(), cell), nz = cells(size.z(), cell);
  auto part = [&](int id, const Eigen::Vector3f& origin, const Eigen::Vector3f& eu, const Eigen::Vector3f& ev, int nu,
                  int nv) {
    add_grid(s, origin, eu, ev, nu, nv);
    part_of_vertex.resize(s.mesh.vertices.size(), id);
  };
  // Inward-facing: the opposite orientation of make_box's faces, placed on the box planes.
  part(0, Eigen::Vector3f(lo.x(), lo.y(), min.z()), ex, ey, nx, ny);   // floor, facing +z
  part(1, Eigen::Vector3f(lo.x(), lo.y(), max.z()), ey, ex, ny, nx);   // ceiling, facing -z
  part(2, Eigen::Vector3f(min.x(), lo.y(), lo.z()), ey, ez, ny, nz);   // x min, facing +x
  part(3, Eigen::Vector3f(max.x(), lo.y(), lo.z()), ez, ey, nz, ny);   // x max, facing -x
  part(4, Eigen::Vector3f(lo.x(), min.y(), lo.z()), ez, ex, nz, nx);   // y min, facing +y
  part(5, Eigen::Vector3f(lo.x(), max.y(), lo.z()), ex, ez, nx, nz);   // y max, facing -y
  return s;
}

}  // namespace adf
