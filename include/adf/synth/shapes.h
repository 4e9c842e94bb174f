#pragma once
// Tessellated primitives for the synthetic scene, each with per-vertex shading normals (unit,
// pointing out of the solid; for the room, into it). Triangles are counter-clockwise seen from
// the side the normals point to.
#include <Eigen/Core>
#include <vector>

#include "adf/core/pose.h"
#include "adf/geometry/triangle_mesh.h"

namespace adf {

struct ShapeMesh {
  TriangleMesh mesh;                     // no colours
  std::vector<Eigen::Vector3f> normals;  // one per vertex

  void append(const ShapeMesh& other);
  // x -> rotation * x + translation (normals rotate).
  void transform(const Rigid3d& to_from_local);
};

// Sphere of `radius` at the origin: `rings` latitude bands, `segments` longitude steps.
ShapeMesh make_sphere(float radius, int rings, int segments);
// Box [-h, h] per axis (h = half_size), each face a grid of cells no larger than `cell`.
ShapeMesh make_box(const Eigen::Vector3f& half_size, float cell);
// Cylinder around z from z = 0 to z = height with caps.
ShapeMesh make_cylinder(float radius, float height, int segments, int stacks);
// Torus around z at the origin: major radius (ring), minor radius (tube).
ShapeMesh make_torus(float major_radius, float minor_radius, int major_segments, int minor_segments);
// The inside of the box [min, max]: floor, ceiling and four walls as separate parts, normals
// pointing inwards. Each part is enlarged by `overlap` past the box edges so that neighbouring
// parts overlap and no ray can leak through a corner. `part_of_vertex` receives 0 floor (z min),
// 1 ceiling, 2 .. 5 walls (x min, x max, y min, y max).
ShapeMesh make_room(const Eigen::Vector3f& min, const Eigen::Vector3f& max, float cell, float overlap,
                    std::vector<int>& part_of_vertex);

}  // namespace adf
