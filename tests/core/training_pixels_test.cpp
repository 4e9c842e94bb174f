// TrainingPixels' sparse-point observations: which (view, point) pairs it keeps, and that each
// ray it draws passes through its point at the distance it reports.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "adf/core/normalization.h"
#include "adf/core/rays.h"

namespace adf {
namespace {

// Four distorted 64x48 views on a circle looking at the origin; three points near it.
Scene points_scene() {
  Scene scene;
  Camera cam;
  cam.model = CameraModel::SimpleRadial;
  cam.width = 64, cam.height = 48;
  cam.fx = cam.fy = 50.0, cam.cx = 32.0, cam.cy = 24.0, cam.k1 = 0.05;
  scene.cameras = {cam};
  for (int i = 0; i < 4; ++i) {
    const double a = 0.5 * M_PI * i;
    const Eigen::Vector3d centre(4.0 * std::cos(a), 4.0 * std::sin(a), 1.0);
    const Eigen::Vector3d z = (-centre).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = z.cross(x);
    View v;
    v.name = "view_" + std::string(1, static_cast<char>('a' + i)) + ".png";
    v.cam_from_world.rotation.row(0) = x.transpose();
    v.cam_from_world.rotation.row(1) = y.transpose();
    v.cam_from_world.rotation.row(2) = z.transpose();
    v.cam_from_world.translation = -(v.cam_from_world.rotation * centre);
    scene.views.push_back(v);
    Image8 img(64, 48);
    for (int p = 0; p < 64 * 48; ++p) img.rgb[3 * p] = static_cast<std::uint8_t>(p % 251);
    scene.images.push_back(img);
  }
  // Point 2 lies behind view 0's camera (x = 6 > 4): that observation is dropped.
  scene.points = {{0.0, 0.0, 0.0}, {0.3, -0.2, 0.4}, {6.0, 0.0, 1.0}};
  scene.point_views = {{0, 1, 2, 3}, {1, 3}, {0, 2}};
  scene.work_from_world = compute_work_from_world(scene);
  return scene;
}

TEST(TrainingPixels, PointRaysPassThroughTheirPoints) {
  const Scene scene = points_scene();
  // Views 0, 1 and 3 train; view 2 is held out: its observations are not drawn.
  const TrainingPixels pixels(scene, {0, 1, 3});
  // Point 0 in views 0, 1, 3; point 1 in 1, 3; point 2 in view 0 only, behind that camera.
  EXPECT_EQ(pixels.num_point_observations(), 5);
  Pcg32 rng(3, 1);
  std::set<int> seen_points;
  for (int i = 0; i < 200; ++i) {
    Ray ray;
    Eigen::Vector3f rgb;
    float t_point = -1.0f;
    pixels.sample_point(rng, ray, rgb, t_point);
    ASSERT_GT(t_point, 0.0f);
    const Eigen::Vector3d at = (ray.origin + t_point * ray.dir).cast<double>();
    int hit = -1;
    for (int p = 0; p < 2; ++p)
      // 1e-5 working units: float rays and the camera model's iterative undistortion.
      if ((at - scene.work_from_world * scene.points[static_cast<size_t>(p)]).norm() < 1e-5) hit = p;
    ASSERT_GE(hit, 0) << "the ray at t_point is at " << at.transpose();
    seen_points.insert(hit);
  }
  EXPECT_EQ(seen_points, (std::set<int>{0, 1}));
}

TEST(TrainingPixels, NoPointObservationsWithoutTracks) {
  Scene scene = points_scene();
  scene.point_views.clear();  // points without tracks (a transforms.json scene, an old model)
  EXPECT_EQ(TrainingPixels(scene, {0, 1, 2, 3}).num_point_observations(), 0);
}

}  // namespace
}  // namespace adf
