#pragma once
// Camera intrinsics and lens distortion.
//
// Conventions (docs/conventions.md): the camera frame is OpenCV's (x right, y down, z forward).
// Pixel (u, v) covers [u, u+1) x [v, v+1) in the frame of K, so its centre is (u + 0.5, v + 0.5)
// (COLMAP's convention). `project` maps a point in the camera frame to continuous pixel
// coordinates in that frame; `unproject` is its inverse up to depth (distortion is inverted
// iteratively).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace adf {

// COLMAP's camera models (their names and parameter orders), plus OPENCV_FISHEYE and FULL_OPENCV
// as COLMAP writes them.
enum class CameraModel {
  SimplePinhole,  // f, cx, cy
  Pinhole,        // fx, fy, cx, cy
  SimpleRadial,   // f, cx, cy, k
  Radial,         // f, cx, cy, k1, k2
  OpenCV,         // fx, fy, cx, cy, k1, k2, p1, p2
  FullOpenCV,     // fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6 (k4..k6 must be 0 here)
  OpenCVFisheye,  // fx, fy, cx, cy, k1, k2, k3, k4
};

std::string_view camera_model_name(CameraModel model);  // "PINHOLE", ...
std::optional<CameraModel> camera_model_from_name(std::string_view name);
int camera_model_colmap_id(CameraModel model);  // COLMAP's numeric model id
std::optional<CameraModel> camera_model_from_colmap_id(int id);
int camera_model_num_params(CameraModel model);

struct Camera {
  CameraModel model = CameraModel::Pinhole;
  int width = 0;
  int height = 0;
  double fx = 1.0, fy = 1.0;  // focal lengths in pixels
  double cx = 0.0, cy = 0.0;  // principal point, pixel-centre convention above
  // Radial-tangential (OpenCV) k1, k2, k3, p1, p2 or fisheye k1..k4; unused ones stay 0.
  double k1 = 0.0, k2 = 0.0, k3 = 0.0, k4 = 0.0, p1 = 0.0, p2 = 0.0;

  bool is_fisheye() const { return model == CameraModel::OpenCVFisheye; }
  bool has_distortion() const;
  Eigen::Matrix3d K() const;

  // Normalised image plane (x/z, y/z) -> distorted normalised plane, and its iterative inverse.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d undistort(const Eigen::Vector2d& xy_distorted) const;

  // Point in the camera frame (z > 0) -> continuous pixel coordinates.
  Eigen::Vector2d project(const Eigen::Vector3d& x_in_cam) const;
  // Continuous pixel coordinates -> ray direction in the camera frame with z = 1.
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel) const;
  // Ray direction (z = 1) through the centre of pixel (u, v).
  Eigen::Vector3d pixel_center_ray(int u, int v) const { return unproject({u + 0.5, v + 0.5}); }

  // The same camera for an image downscaled by `factor` (pixel edges stay aligned, so
  // f, c divide by factor; width and height are rounded down as the image is).
  Camera downscaled(int factor) const;
  // The inverse for the original image of width x height pixels (downscaled rounded its size
  // down): f, c multiply by factor.
  Camera upscaled(int factor, int original_width, int original_height) const;

  // COLMAP parameter vector of `model`, and its inverse (throws InputError on a wrong count;
  // `where` names the file and field for the message).
  std::vector<double> colmap_params() const;
  static Camera from_colmap_params(CameraModel model, int width, int height,
                                   const std::vector<double>& params, const std::string& where);
};

}  // namespace adf
