#include "adf/bake/flow_from_depth.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <vector>

namespace adf::bake {
namespace {

Camera pinhole(int w, int h, double fx, double fy, double cx, double cy) {
  Camera c;
  c.model = CameraModel::Pinhole;
  c.width = w;
  c.height = h;
  c.fx = fx, c.fy = fy, c.cx = cx, c.cy = cy;
  return c;
}

Eigen::Matrix3d rotation(double ax_deg, double ay_deg, double az_deg) {
  const double k = 3.14159265358979323846 / 180.0;
  return (Eigen::AngleAxisd(az_deg * k, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ay_deg * k, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(ax_deg * k, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// z-depths of the plane n . x_in_cam = d seen by camera `cam` (cam frame coordinates).
std::vector<float> plane_depth(const Camera& cam, const Eigen::Vector3d& n, double d) {
  std::vector<float> depth(static_cast<std::size_t>(cam.width) * cam.height);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d ray = cam.K().inverse() * Eigen::Vector3d(x + 0.5, y + 0.5, 1.0);
      depth[static_cast<std::size_t>(y) * cam.width + x] = static_cast<float>(d / n.dot(ray));
    }
  return depth;
}

TEST(FlowFromDepth, TiltedPlaneMatchesThePlaneInducedHomography) {
  const Camera cam_i = pinhole(64, 48, 60.0, 62.0, 32.3, 23.9);
  const Camera cam_j = pinhole(70, 50, 66.0, 65.0, 35.2, 24.6);
  Rigid3d cam_from_world_i{rotation(3.0, -4.0, 10.0), Eigen::Vector3d(0.3, -0.2, 1.0)};
  Rigid3d cam_from_world_j{rotation(-2.0, 5.0, 8.0), Eigen::Vector3d(0.15, -0.1, 0.8)};
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const double d = 3.0;
  const std::vector<float> depth = plane_depth(cam_i, n, d);
  const DepthReprojection out = flow_from_depth(depth, cam_i, cam_j, cam_from_world_i, cam_from_world_j);

  // Closed form in double: x_j = (R + t n^T / d) x_i on the plane, p' ~ K_j (R + t n^T / d) K_i^-1 p.
  const Rigid3d j_from_i = cam_from_world_j * cam_from_world_i.inverse();
  const Eigen::Matrix3d plane_map = j_from_i.rotation + j_from_i.translation * n.transpose() / d;
  const Eigen::Matrix3d homography = cam_j.K() * plane_map * cam_i.K().inverse();
  int valid = 0, invalid = 0;
  for (int y = 0; y < cam_i.height; ++y)
    for (int x = 0; x < cam_i.width; ++x) {
      const Eigen::Vector3d p(x + 0.5, y + 0.5, 1.0);
      const Eigen::Vector3d q = homography * p;
      const Eigen::Vector2d expected = q.hnormalized() - p.head<2>();
      // 1e-3 px: float32 depths and flows of tens of pixels (the closed form is exact).
      EXPECT_NEAR(out.flow.u(x, y), expected.x(), 1e-3) << x << "," << y;
      EXPECT_NEAR(out.flow.v(x, y), expected.y(), 1e-3) << x << "," << y;
      const Eigen::Vector3d x_in_i = cam_i.K().inverse() * p * (d / n.dot(cam_i.K().inverse() * p));
      const double z_in_j = (plane_map * x_in_i).z();
      const std::size_t k = out.flow.index(x, y);
      // 1e-5 relative: float32 storage of depths of a few metres.
      EXPECT_NEAR(out.depth_z_in_j[k], z_in_j, 1e-5 * z_in_j);
      EXPECT_NEAR(out.tau[k], z_in_j / x_in_i.z(), 1e-5);
      const Eigen::Vector2d target = q.hnormalized();
      const bool inside = target.x() >= 0 && target.x() < cam_j.width && target.y() >= 0 && target.y() < cam_j.height;
      const double margin = std::min({target.x(), cam_j.width - target.x(), target.y(), cam_j.height - target.y()});
      if (std::fabs(margin) > 1e-3) {
        EXPECT_EQ(out.flow.is_valid(x, y), inside) << x << "," << y;
      }
      (out.flow.is_valid(x, y) ? valid : invalid)++;
    }
  // The motion is chosen so that both cases occur.
  EXPECT_GT(valid, 1000);
  EXPECT_GT(invalid, 10);
}

TEST(FlowFromDepth, PureForwardMotionGivesTheDepthRatio) {
  const Camera cam = pinhole(32, 24, 30.0, 30.0, 16.0, 12.0);
  const std::vector<float> depth(32 * 24, 4.0f);
  Rigid3d cam_from_world_j;
  cam_from_world_j.translation = Eigen::Vector3d(0.0, 0.0, -1.0);  // camera j is 1 m further forward
  const DepthReprojection out = flow_from_depth(depth, cam, cam, Rigid3d{}, cam_from_world_j);
  for (std::size_t k = 0; k < depth.size(); ++k) {
    EXPECT_FLOAT_EQ(out.depth_z_in_j[k], 3.0f);
    EXPECT_FLOAT_EQ(out.tau[k], 0.75f);
  }
  // Expansion about the principal point by 4 / 3: pixel centre (0.5, 0.5) is 15.5 px left of it.
  EXPECT_NEAR(out.flow.u(0, 0), -15.5 / 3.0, 1e-5);  // 1e-5: float32 flow of a few pixels
  EXPECT_NEAR(out.flow.v(0, 0), -11.5 / 3.0, 1e-5);
  EXPECT_FALSE(out.flow.is_valid(0, 0));  // expands out of frame j
  EXPECT_TRUE(out.flow.is_valid(16, 12));
}

TEST(FlowFromDepth, DistortedCamerasRoundTrip) {
  Camera cam = pinhole(40, 30, 35.0, 36.0, 20.2, 14.7);
  cam.model = CameraModel::OpenCV;
  cam.k1 = -0.12, cam.k2 = 0.02, cam.p1 = 0.001, cam.p2 = -0.0015;
  const std::vector<float> near(40 * 30, 2.0f), far(40 * 30, 7.0f);
  // Same pose: no flow, through the iterative undistortion.
  const DepthReprojection same = flow_from_depth(near, cam, cam, Rigid3d{}, Rigid3d{});
  for (float f : same.flow.uv) EXPECT_NEAR(f, 0.0f, 1e-3);  // 1e-3 px: undistortion iterations
  // A pure rotation: the flow does not depend on depth, and the target pixel's ray in camera j
  // is the rotated ray of camera i.
  const Rigid3d rotated{rotation(1.0, 2.0, -3.0), Eigen::Vector3d::Zero()};
  const DepthReprojection a = flow_from_depth(near, cam, cam, Rigid3d{}, rotated);
  const DepthReprojection b = flow_from_depth(far, cam, cam, Rigid3d{}, rotated);
  for (int y = 0; y < 30; y += 3)
    for (int x = 0; x < 40; x += 3) {
      EXPECT_NEAR(a.flow.u(x, y), b.flow.u(x, y), 1e-3);  // 1e-3 px: float32 and undistortion
      EXPECT_NEAR(a.flow.v(x, y), b.flow.v(x, y), 1e-3);
      if (!a.flow.is_valid(x, y)) continue;
      const Eigen::Vector2d p(x + 0.5, y + 0.5);
      const Eigen::Vector2d q = p + Eigen::Vector2d(a.flow.u(x, y), a.flow.v(x, y));
      const Eigen::Vector3d ray_j = cam.unproject(q).normalized();
      const Eigen::Vector3d expected = (rotated.rotation * cam.unproject(p)).normalized();
      EXPECT_LT((ray_j - expected).norm(), 1e-4);  // 1e-4 rad: ~0.004 px at f = 35 px, float32 flow
    }
}

TEST(FlowFromDepth, InvalidDepthBehindAndOutOfFrame) {
  const Camera cam = pinhole(8, 6, 8.0, 8.0, 4.0, 3.0);
  std::vector<float> depth(48, 2.0f);
  depth[0] = std::numeric_limits<float>::quiet_NaN();
  depth[1] = -1.0f;
  depth[2] = std::numeric_limits<float>::infinity();
  Rigid3d ahead;  // camera j 3 m ahead of camera i: the plane at 2 m is behind it
  ahead.translation = Eigen::Vector3d(0.0, 0.0, -3.0);
  const DepthReprojection behind = flow_from_depth(depth, cam, cam, Rigid3d{}, ahead);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(behind.flow.valid[k], 0);
    EXPECT_TRUE(std::isnan(behind.depth_z_in_j[k]));
    EXPECT_TRUE(std::isnan(behind.tau[k]));
    EXPECT_EQ(behind.flow.uv[2 * k], 0.0f);
  }
  for (std::size_t k = 3; k < depth.size(); ++k) {
    EXPECT_EQ(behind.flow.valid[k], 0);
    EXPECT_FLOAT_EQ(behind.depth_z_in_j[k], -1.0f);
    EXPECT_FLOAT_EQ(behind.tau[k], -0.5f);
  }
  Rigid3d sideways;  // 10 m to the side: everything leaves the frame, flow is still reported
  sideways.translation = Eigen::Vector3d(10.0, 0.0, 0.0);
  const DepthReprojection out = flow_from_depth(depth, cam, cam, Rigid3d{}, sideways);
  for (std::size_t k = 3; k < depth.size(); ++k) {
    EXPECT_EQ(out.flow.valid[k], 0);
    EXPECT_NEAR(out.flow.uv[2 * k], 8.0 * 10.0 / 2.0, 1e-4);  // f * t / z; 1e-4: float32 of 40 px
  }
}

TEST(FlowFromDepth, ImageOverloadUsesTheZChannel) {
  const Camera cam = pinhole(5, 4, 5.0, 5.0, 2.5, 2.0);
  ImageF depth(5, 4, 2);
  depth.channel_names = {"A", "Z"};
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) depth.at(x, y, 0) = -1.0f, depth.at(x, y, 1) = 2.0f;
  Rigid3d shifted;
  shifted.translation = Eigen::Vector3d(0.2, 0.0, 0.0);
  const DepthReprojection out = flow_from_depth(depth, cam, cam, Rigid3d{}, shifted);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) EXPECT_NEAR(out.flow.u(x, y), 5.0 * 0.2 / 2.0, 1e-5);  // float32 of 0.5 px
}

}  // namespace
}  // namespace adf::bake
