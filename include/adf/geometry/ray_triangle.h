#pragma once
// Brute-force ray/triangle intersection in double precision (Moller-Trumbore): the plain
// reference the Embree queries are tested against.
#include <Eigen/Core>
#include <limits>
#include <optional>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

struct RayTriangleHit {
  double t = std::numeric_limits<double>::infinity();  // t_ray, units of |direction|
  double u = 0.0, v = 0.0;  // point = (1 - u - v) v0 + u v1 + v v2
};

// The hit of origin + t * direction with triangle (v0, v1, v2) for t in [t_near, t_far], both
// faces counted; nullopt on a miss or a degenerate triangle / parallel ray.
std::optional<RayTriangleHit> intersect_ray_triangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                     const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                                     const Eigen::Vector3d& v2, double t_near, double t_far);

struct BruteForceHit {
  double t = std::numeric_limits<double>::infinity();  // inf on a miss
  int prim_id = -1;
  double u = 0.0, v = 0.0;
};

// The nearest hit over every triangle of the mesh (O(triangles) per ray).
BruteForceHit intersect_brute_force(const TriangleMesh& mesh, const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& direction, double t_near = 0.0,
                                    double t_far = std::numeric_limits<double>::infinity());

}  // namespace adf
