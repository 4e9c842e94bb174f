#include "adf/core/camera.h"

#include <array>
#include <Eigen/LU>
#include <cmath>

#include "adf/core/error.h"

namespace adf {
namespace {

struct ModelInfo {
  CameraModel model;
  std::string_view name;
  int colmap_id;
  int num_params;
};

constexpr std::array<ModelInfo, 7> kModels = {{
    {CameraModel::SimplePinhole, "SIMPLE_PINHOLE", 0, 3},
    {CameraModel::Pinhole, "PINHOLE", 1, 4},
    {CameraModel::SimpleRadial, "SIMPLE_RADIAL", 2, 4},
    {CameraModel::Radial, "RADIAL", 3, 5},
    {CameraModel::OpenCV, "OPENCV", 4, 8},
    {CameraModel::OpenCVFisheye, "OPENCV_FISHEYE", 5, 8},
    {CameraModel::FullOpenCV, "FULL_OPENCV", 6, 12},
}};

const ModelInfo& info(CameraModel model) {
  for (const auto& m : kModels)
    if (m.model == model) return m;
  ADF_CHECK(false, "unknown camera model enum");
  return kModels[0];
}

}  // namespace

std::string_view camera_model_name(CameraModel model) { return info(model).name; }
int camera_model_colmap_id(CameraModel model) { return info(model).colmap_id; }
int camera_model_num_params(CameraModel model) { return info(model).num_params; }

std::optional<CameraModel> camera_model_from_name(std::string_view name) {
  for (const auto& m : kModels)
    if (m.name == name) return m.model;
  return std::nullopt;
}

std::optional<CameraModel> camera_model_from_colmap_id(int id) {
  for (const auto& m : kModels)
    if (m.colmap_id == id) return m.model;
  return std::nullopt;
}

bool Camera::has_distortion() const {
  return k1 != 0.0 || k2 != 0.0 || k3 != 0.0 || k4 != 0.0 || p1 != 0.0 || p2 != 0.0;
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = fx;
  k(1, 1) = fy;
  k(0, 2) = cx;
  k(1, 2) = cy;
  return k;
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& xy) const {
  const double x = xy.x(), y = xy.y();
  if (is_fisheye()) {
    // OpenCV fisheye: theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8).
    const double r = std::sqrt(x * x + y * y);
    if (r < 1e-12) return xy;
    const double theta = std::atan(r);
    const double t2 = theta * theta;
    const double theta_d = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))));
    return xy * (theta_d / r);
  }
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  return {x * radial + dx, y * radial + dy};
}

Eigen::Vector2d Camera::undistort(const Eigen::Vector2d& xy_distorted) const {
  if (!has_distortion()) return xy_distorted;
  if (is_fisheye()) {
    // Invert theta_d(theta) by Newton's method, then x = tan(theta) * xy_d / r_d.
    const double r_d = xy_distorted.norm();
    if (r_d < 1e-12) return xy_distorted;
    double theta = r_d;
    for (int it = 0; it < 20; ++it) {
      const double t2 = theta * theta;
      const double f = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4)))) - r_d;
      const double df = 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4)));
      const double step = f / df;
      theta -= step;
      if (std::abs(step) < 1e-14) break;
    }
    return xy_distorted * (std::tan(theta) / r_d);
  }
  // Newton's method on distort(xy) = xy_distorted with the analytic 2x2 Jacobian.
  Eigen::Vector2d xy = xy_distorted;
  for (int it = 0; it < 30; ++it) {
    const double x = xy.x(), y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial_dr2 = k1 + r2 * (2.0 * k2 + r2 * 3.0 * k3);
    Eigen::Matrix2d J;
    J(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * p1 * y + 6.0 * p2 * x;
    J(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
    J(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
    J(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * p1 * y + 2.0 * p2 * x;
    const Eigen::Vector2d residual = distort(xy) - xy_distorted;
    const Eigen::Vector2d step = J.lu().solve(residual);
    xy -= step;
    if (step.squaredNorm() < 1e-28) break;
  }
  return xy;
}

Eigen::Vector2d Camera::project(const Eigen::Vector3d& x_in_cam) const {
  const Eigen::Vector2d xy(x_in_cam.x() / x_in_cam.z(), x_in_cam.y() / x_in_cam.z());
  const Eigen::Vector2d d = distort(xy);
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector3d Camera::unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  const Eigen::Vector2d xy = undistort(d);
  return {xy.x(), xy.y(), 1.0};
}

Camera Camera::downscaled(int factor) const {
  ADF_CHECK(factor >= 1, "downscale factor must be >= 1");
  Camera c = *this;
  const double s = 1.0 / factor;
  c.fx *= s;
  c.fy *= s;
  c.cx *= s;
  c.cy *= s;
  c.width = width / factor;
  c.height = height / factor;
  return c;
}

Camera Camera::upscaled(int factor, int original_width, int original_height) const {
  ADF_CHECK(factor >= 1, "upscale factor must be >= 1");
  Camera c = *this;
  c.fx *= factor;
  c.fy *= factor;
  c.cx *= factor;
  c.cy *= factor;
  c.width = original_width;
  c.height = original_height;
  return c;
}

std::vector<double> Camera::colmap_params() const {
  switch (model) {
    case CameraModel::SimplePinhole: return {fx, cx, cy};
    case CameraModel::Pinhole: return {fx, fy, cx, cy};
    case CameraModel::SimpleRadial: return {fx, cx, cy, k1};
    case CameraModel::Radial: return {fx, cx, cy, k1, k2};
    case CameraModel::OpenCV: return {fx, fy, cx, cy, k1, k2, p1, p2};
    case CameraModel::OpenCVFisheye: return {fx, fy, cx, cy, k1, k2, k3, k4};
    case CameraModel::FullOpenCV: return {fx, fy, cx, cy, k1, k2, p1, p2, k3, 0.0, 0.0, 0.0};
  }
  ADF_CHECK(false, "unknown camera model enum");
  return {};
}

Camera Camera::from_colmap_params(CameraModel model, int width, int height,
                                  const std::vector<double>& p, const std::string& where) {
  const int expected = camera_model_num_params(model);
  if (static_cast<int>(p.size()) != expected) {
    throw_input_error(where, "params",
                      "expected " + std::to_string(expected) + " parameters for " +
                          std::string(camera_model_name(model)) + ", got " + std::to_string(p.size()));
  }
  for (size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i]))
      throw_input_error(where, "params[" + std::to_string(i) + "]", "expected a finite number");
  }
  if (width <= 0 || height <= 0) {
    throw_input_error(where, "width/height",
                      "expected a positive size, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  Camera c;
  c.model = model;
  c.width = width;
  c.height = height;
  switch (model) {
    case CameraModel::SimplePinhole:
      c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2];
      break;
    case CameraModel::Pinhole:
      c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
      break;
    case CameraModel::SimpleRadial:
      c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2], c.k1 = p[3];
      break;
    case CameraModel::Radial:
      c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2], c.k1 = p[3], c.k2 = p[4];
      break;
    case CameraModel::OpenCV:
      c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
      c.k1 = p[4], c.k2 = p[5], c.p1 = p[6], c.p2 = p[7];
      break;
    case CameraModel::OpenCVFisheye:
      c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
      c.k1 = p[4], c.k2 = p[5], c.k3 = p[6], c.k4 = p[7];
      break;
    case CameraModel::FullOpenCV:
      c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
      c.k1 = p[4], c.k2 = p[5], c.p1 = p[6], c.p2 = p[7], c.k3 = p[8];
      if (p[9] != 0.0 || p[10] != 0.0 || p[11] != 0.0)
        throw_input_error(where, "params[9..11]",
                          "FULL_OPENCV rational terms k4..k6 are not supported: expected 0");
      break;
  }
  if (!(c.fx > 0.0) || !(c.fy > 0.0))
    throw_input_error(where, "params", "expected positive focal lengths");
  return c;
}

}  // namespace adf
