#pragma once
// Rigid and similarity transforms, named by what they map: `cam_from_world` takes a point in
// the world frame to the camera frame (x_in_cam = cam_from_world * x_in_world).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace adf {

struct Rigid3d {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  Rigid3d operator*(const Rigid3d& b) const {
    return {rotation * b.rotation, rotation * b.translation + translation};
  }
  Rigid3d inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return {rt, -(rt * translation)};
  }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation;
    m.topRightCorner<3, 1>() = translation;
    return m;
  }
  static Rigid3d from_matrix(const Eigen::Matrix4d& m) {
    return {m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>()};
  }
};

// Camera centre in the world frame of a cam_from_world pose.
inline Eigen::Vector3d camera_center(const Rigid3d& cam_from_world) {
  return -(cam_from_world.rotation.transpose() * cam_from_world.translation);
}

// OpenGL camera axes (x right, y up, looking down -z; transforms.json) <-> OpenCV camera
// axes (x right, y down, looking down +z; everything inside adf). Flipping y and z.
inline Eigen::Matrix4d opengl_from_opencv() {
  return Eigen::Vector4d(1.0, -1.0, -1.0, 1.0).asDiagonal();
}

// x_b = scale * (rotation * x_a) + translation. Used for the scene normalisation
// (work_from_world) that maps the input's world frame into the field's working box.
struct Sim3d {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
    return scale * (rotation * x) + translation;
  }
  Sim3d inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return {1.0 / scale, rt, -(rt * translation) / scale};
  }
  // Transforms a camera pose: given cam_from_a, returns cam_from_b (with b = this * a), where
  // the camera frame keeps its own metric units scaled by `scale` (depths multiply by scale).
  Rigid3d transform_cam_from(const Rigid3d& cam_from_a) const {
    const Rigid3d a_from_cam = cam_from_a.inverse();
    Rigid3d b_from_cam;
    b_from_cam.rotation = rotation * a_from_cam.rotation;
    b_from_cam.translation = (*this) * a_from_cam.translation;
    return b_from_cam.inverse();
  }
};

}  // namespace adf
