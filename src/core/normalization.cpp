#include "adf/core/normalization.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace adf {
namespace {

// Per-axis order statistic sorted[round(q (n - 1))] of a non-empty point set.
Eigen::Vector3d percentile(const std::vector<Eigen::Vector3d>& points, double q) {
  Eigen::Vector3d result;
  std::vector<double> values(points.size());
  const auto rank = static_cast<std::size_t>(std::lround(q * static_cast<double>(points.size() - 1)));
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t i = 0; i < points.size(); ++i) values[i] = points[i][axis];
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank), values.end());
    result[axis] = values[rank];
  }
  return result;
}

double camera_radius(const Scene& scene, const Eigen::Vector3d& focus) {
  double radius = 0.0;
  for (const View& v : scene.views) radius = std::max(radius, (camera_center(v.cam_from_world) - focus).norm());
  return radius;
}

}  // namespace

Eigen::Vector3d compute_focus_point(const Scene& scene) {
  if (scene.views.empty()) return Eigen::Vector3d::Zero();
  // Closest point to the optical axes: minimise sum |(I - d d^T)(p - c)|^2.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector3d center_sum = Eigen::Vector3d::Zero();
  for (const View& v : scene.views) {
    const Eigen::Vector3d c = camera_center(v.cam_from_world);
    const Eigen::Vector3d d = v.cam_from_world.rotation.row(2).transpose();  // camera z in the world
    const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += projector;
    b += projector * c;
    center_sum += c;
  }
  const double n = static_cast<double>(scene.views.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a / n);
  if (eig.eigenvalues().minCoeff() >= 0.05) {
    const Eigen::Vector3d p = a.ldlt().solve(b);
    int in_front = 0;
    for (const View& v : scene.views) in_front += (v.cam_from_world * p).z() > 0.0 ? 1 : 0;
    if (2 * in_front >= static_cast<int>(scene.views.size())) return p;
  }
  if (!scene.points.empty()) return percentile(scene.points, 0.5);
  return center_sum / n;
}

Sim3d compute_work_from_world(const Scene& scene) {
  const Eigen::Vector3d focus = compute_focus_point(scene);
  const double radius = camera_radius(scene, focus);
  Sim3d work_from_world;
  work_from_world.scale = radius > 1e-12 ? 1.0 / radius : 1.0;
  work_from_world.translation = -work_from_world.scale * focus;
  return work_from_world;
}

SceneBoundsSummary summarize_bounds(const Scene& scene) {
  SceneBoundsSummary s;
  if (!scene.views.empty()) {
    s.camera_min = s.camera_max = camera_center(scene.views.front().cam_from_world);
    for (const View& v : scene.views) {
      const Eigen::Vector3d c = camera_center(v.cam_from_world);
      s.camera_min = s.camera_min.cwiseMin(c);
      s.camera_max = s.camera_max.cwiseMax(c);
    }
  }
  s.focus_point = compute_focus_point(scene);
  s.camera_radius = camera_radius(scene, s.focus_point);
  s.has_points = !scene.points.empty();
  if (s.has_points) {
    s.points_min = percentile(scene.points, 0.01);
    s.points_max = percentile(scene.points, 0.99);
  }
  return s;
}

}  // namespace adf
