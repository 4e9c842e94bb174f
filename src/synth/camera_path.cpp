#include "adf/synth/camera_path.h"

#include <cmath>
#include <numbers>

#include "adf/core/error.h"

namespace adf {

Camera make_pinhole_camera(int width, int height, double fov_x_deg) {
  Camera camera;
  camera.model = CameraModel::Pinhole;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = 0.5 * width / std::tan(0.5 * fov_x_deg * std::numbers::pi / 180.0);
  camera.cx = 0.5 * width;
  camera.cy = 0.5 * height;
  return camera;
}

Rigid3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right_raw = forward.cross(up);
  ADF_CHECK(right_raw.norm() > 1e-9, "look_at: viewing direction parallel to up");
  const Eigen::Vector3d right = right_raw.normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Rigid3d world_from_cam;
  world_from_cam.rotation.col(0) = right;
  world_from_cam.rotation.col(1) = down;
  world_from_cam.rotation.col(2) = forward;
  world_from_cam.translation = eye;
  return world_from_cam.inverse();
}

std::vector<Rigid3d> make_orbit_cameras(int views, const OrbitOptions& o, SynthRng& rng) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const double start = rng.uniform(0.0, two_pi);
  const double radius_phase = rng.uniform(0.0, two_pi), height_phase = rng.uniform(0.0, two_pi);
  const double wobble_phase_x = rng.uniform(0.0, two_pi), wobble_phase_y = rng.uniform(0.0, two_pi);
  const double radius_mid = 0.5 * (o.min_radius + o.max_radius), radius_amp = 0.5 * (o.max_radius - o.min_radius);
  const double height_mid = 0.5 * (o.min_height + o.max_height), height_amp = 0.5 * (o.max_height - o.min_height);
  std::vector<Rigid3d> poses;
  poses.reserve(static_cast<std::size_t>(views));
  const double step = two_pi / views;
  for (int i = 0; i < views; ++i) {
    const double angle = start + step * (i + rng.uniform(-0.25, 0.25));
    // Two and three bumps per turn: a smooth path that varies distance and elevation.
    const double radius = radius_mid + radius_amp * std::sin(2.0 * angle + radius_phase);
    const double height = height_mid + height_amp * std::sin(3.0 * angle + height_phase);
    const Eigen::Vector3d eye = o.center + Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle), 0.0);
    const Eigen::Vector3d eye_at_height(eye.x(), eye.y(), height);
    const Eigen::Vector3d target =
        o.target + o.target_wobble * Eigen::Vector3d(std::sin(angle + wobble_phase_x), std::sin(2.0 * angle + wobble_phase_y),
                                                     0.5 * std::sin(3.0 * angle));
    poses.push_back(look_at(eye_at_height, target, Eigen::Vector3d::UnitZ()));
  }
  return poses;
}

}  // namespace adf
