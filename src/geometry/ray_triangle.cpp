#include "adf/geometry/ray_triangle.h"

#include <cmath>

namespace adf {

std::optional<RayTriangleHit> intersect_ray_triangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                     const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                                     const Eigen::Vector3d& v2, double t_near, double t_far) {
  const Eigen::Vector3d e1 = v1 - v0;
  const Eigen::Vector3d e2 = v2 - v0;
  const Eigen::Vector3d p = direction.cross(e2);
  const double det = e1.dot(p);
  if (det == 0.0 || !std::isfinite(det)) return std::nullopt;
  const double inv_det = 1.0 / det;
  const Eigen::Vector3d s = origin - v0;
  const double u = s.dot(p) * inv_det;
  if (u < 0.0 || u > 1.0) return std::nullopt;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = direction.dot(q) * inv_det;
  if (v < 0.0 || u + v > 1.0) return std::nullopt;
  const double t = e2.dot(q) * inv_det;
  if (t < t_near || t > t_far) return std::nullopt;
  return RayTriangleHit{t, u, v};
}

BruteForceHit intersect_brute_force(const TriangleMesh& mesh, const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& direction, double t_near, double t_far) {
  BruteForceHit best;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& tri = mesh.triangles[i];
    const auto hit = intersect_ray_triangle(origin, direction, mesh.vertices[static_cast<std::size_t>(tri[0])].cast<double>(),
                                            mesh.vertices[static_cast<std::size_t>(tri[1])].cast<double>(),
                                            mesh.vertices[static_cast<std::size_t>(tri[2])].cast<double>(), t_near,
                                            std::min(t_far, best.t));
    if (hit && hit->t < best.t) best = BruteForceHit{hit->t, static_cast<int>(i), hit->u, hit->v};
  }
  return best;
}

}  // namespace adf
