#pragma once
// The synthetic scene's cameras: pinhole intrinsics from a horizontal field of view and poses on
// a smooth, seed-jittered orbit around the objects.
#include <Eigen/Core>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/pose.h"
#include "adf/synth/random.h"

namespace adf {

// PINHOLE, fx = fy = (width / 2) / tan(fov_x / 2), principal point at the image centre
// (cx = width / 2, cy = height / 2 in the pixel-centre convention of camera.h).
Camera make_pinhole_camera(int width, int height, double fov_x_deg);

// cam_from_world of an OpenCV camera at `eye` looking at `target` (x right, y down, z forward),
// with world `up` pointing up in the image.
Rigid3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

struct OrbitOptions {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // the orbit's axis passes here, along +z
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // where the cameras look
  double min_radius = 2.5, max_radius = 3.3;         // horizontal distance from the axis
  double min_height = 0.9, max_height = 2.0;         // world z of the camera centres
  double target_wobble = 0.15;                       // metres the look-at point drifts
};

// `views` cameras once around the orbit: angle steps of 2 pi / views with a seeded jitter of up
// to a quarter step; radius, height and look-at point vary smoothly (low-order sinusoids of the
// angle with seeded phases) and stay within the option bounds.
std::vector<Rigid3d> make_orbit_cameras(int views, const OrbitOptions& options, SynthRng& rng);

}  // namespace adf
