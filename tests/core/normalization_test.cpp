#include "adf/core/normalization.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace adf {
namespace {

// A view at `center` whose optical axis (camera +z) points along `forward`.
View view_looking(const Eigen::Vector3d& center, const Eigen::Vector3d& forward) {
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d helper = std::abs(z.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = z.cross(helper).normalized();
  Eigen::Matrix3d world_from_cam;
  world_from_cam << x, z.cross(x), z;
  View v;
  v.cam_from_world = Rigid3d{world_from_cam, center}.inverse();
  return v;
}

// Cameras on a noisy sphere around `target`, looking at it (an inward-looking capture).
Scene inward_scene(const Eigen::Vector3d& target, double radius) {
  Scene scene;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    scene.views.push_back(view_looking(target + radius * dir, -dir));
  }
  return scene;
}

TEST(Normalization, InwardCamerasFocusOnTheirTarget) {
  const Eigen::Vector3d target(1.0, -2.0, 0.5);
  Scene scene = inward_scene(target, 4.0);
  scene.points = {{100, 100, 100}};  // the axes win over the points for an inward capture
  // 1e-9: the axes meet exactly at the target; only rounding remains.
  EXPECT_LT((compute_focus_point(scene) - target).norm(), 1e-9);
  const Sim3d work_from_world = compute_work_from_world(scene);
  EXPECT_NEAR(work_from_world.scale, 0.25, 1e-9);  // 1e-9: as above
  EXPECT_LT((work_from_world * target).norm(), 1e-9);
  double farthest = 0.0;
  for (const View& v : scene.views) farthest = std::max(farthest, (work_from_world * camera_center(v.cam_from_world)).norm());
  EXPECT_NEAR(farthest, 1.0, 1e-9);  // 1e-9: as above
}

TEST(Normalization, ForwardFacingUsesPointsMedianElseCameraMean) {
  Scene scene;
  for (int i = 0; i < 5; ++i) scene.views.push_back(view_looking({0.1 * i, 0.05 * i, 0.0}, {0.0, 0.0, 1.0}));
  // Parallel axes: the least-squares system is singular, so the camera mean is used.
  // 1e-12: a mean of five small numbers.
  EXPECT_LT((compute_focus_point(scene) - Eigen::Vector3d(0.2, 0.1, 0.0)).norm(), 1e-12);
  scene.points = {{0, 0, 5}, {1, 0, 6}, {0, 1, 7}, {-1, -1, 8}, {50, 50, 900}};
  EXPECT_EQ(compute_focus_point(scene), Eigen::Vector3d(0, 0, 7)) << "per-axis median, robust to the outlier";
}

TEST(Normalization, DivergentCamerasFallBackToCameraMean) {
  // Cameras on a circle looking outward: the axes meet behind every camera.
  Scene scene;
  for (int i = 0; i < 8; ++i) {
    const double a = i * 2.0 * 3.141592653589793 / 8;
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0.3);
    scene.views.push_back(view_looking(Eigen::Vector3d(5, 0, 0) + 2.0 * Eigen::Vector3d(d.x(), d.y(), 0), d));
  }
  // 1e-12: a mean of eight numbers symmetric about (5, 0, 0).
  EXPECT_LT((compute_focus_point(scene) - Eigen::Vector3d(5, 0, 0)).norm(), 1e-12);
}

TEST(Normalization, SingleCameraKeepsScaleOne) {
  Scene scene;
  scene.views.push_back(view_looking({1, 2, 3}, {0, 0, 1}));
  const Sim3d work_from_world = compute_work_from_world(scene);
  EXPECT_EQ(work_from_world.scale, 1.0);
  EXPECT_EQ(work_from_world * Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero());
}

TEST(Normalization, BoundsSummaryPercentiles) {
  Scene scene = inward_scene(Eigen::Vector3d::Zero(), 2.0);
  for (int i = 0; i <= 100; ++i) scene.points.emplace_back(i, -i, 0.5 * i);
  const SceneBoundsSummary s = summarize_bounds(scene);
  EXPECT_TRUE(s.has_points);
  EXPECT_EQ(s.points_min, Eigen::Vector3d(1, -99, 0.5));
  EXPECT_EQ(s.points_max, Eigen::Vector3d(99, -1, 49.5));
  EXPECT_NEAR(s.camera_radius, 2.0, 1e-9);  // 1e-9: rounding of the pose arithmetic
  EXPECT_LE(s.camera_min.maxCoeff(), 0.0);
  EXPECT_GE(s.camera_max.minCoeff(), 0.0);
  EXPECT_FALSE(summarize_bounds(inward_scene(Eigen::Vector3d::Zero(), 1.0)).has_points);
}

}  // namespace
}  // namespace adf
