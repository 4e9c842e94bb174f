// The bake pieces together on an analytic scene: a textured plane seen by two cameras. The
// depth-induced flow must carry frame j's image back onto frame i (SSIM ~1), warped depth must
// agree with the reprojected depth (M_dc ~0), and a wrong flow must be rejected.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "adf/bake/flow_from_depth.h"
#include "adf/bake/masks.h"
#include "adf/bake/ssim.h"
#include "adf/bake/warp.h"

namespace adf::bake {
namespace {

constexpr double kPlaneZ = 5.0;  // the world plane z = 5, textured in x and y

Eigen::Vector3f plane_colour(double x, double y) {
  return {static_cast<float>(0.5 + 0.3 * std::sin(2.1 * x) * std::cos(1.7 * y)),
          static_cast<float>(0.5 + 0.25 * std::cos(1.3 * x + 0.8 * y)),
          static_cast<float>(0.4 + 0.2 * std::sin(3.0 * y))};
}

// Renders colour and z-depth of the plane by ray casting.
void render(const Camera& cam, const Rigid3d& cam_from_world, ImageF& rgb, ImageF& depth) {
  rgb = ImageF(cam.width, cam.height, 3);
  depth = ImageF(cam.width, cam.height, 1);
  const Rigid3d world_from_cam = cam_from_world.inverse();
  const Eigen::Vector3d origin = world_from_cam.translation;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d dir = world_from_cam.rotation * cam.pixel_center_ray(x, y);  // z_cam = 1
      const double t = (kPlaneZ - origin.z()) / dir.z();
      const Eigen::Vector3d hit = origin + t * dir;
      const Eigen::Vector3f c = plane_colour(hit.x(), hit.y());
      for (int k = 0; k < 3; ++k) rgb.at(x, y, k) = c[k];
      depth.at(x, y) = static_cast<float>(t);  // t along a z = 1 camera ray is z-depth
    }
}

TEST(ReprojectionPipeline, DepthFlowWarpsFrameJOntoFrameI) {
  Camera cam;
  cam.width = 80, cam.height = 60, cam.fx = cam.fy = 70.0, cam.cx = 40.0, cam.cy = 30.0;
  const Rigid3d cam_from_world_i{};
  const Rigid3d cam_from_world_j{Eigen::AngleAxisd(0.04, Eigen::Vector3d(0.3, 1.0, 0.1).normalized()).toRotationMatrix(),
                                 Eigen::Vector3d(-0.4, 0.1, 0.3)};
  ImageF rgb_i, depth_i, rgb_j, depth_j;
  render(cam, cam_from_world_i, rgb_i, depth_i);
  render(cam, cam_from_world_j, rgb_j, depth_j);

  const DepthReprojection reprojection = flow_from_depth(depth_i, cam, cam, cam_from_world_i, cam_from_world_j);
  const WarpResult warped = warp_bilinear(rgb_j, reprojection.flow);
  const SsimResult s = ssim(rgb_i, warped.image);
  const ImageF m_ssim = ssim_error_map(s.map);
  const WarpResult warped_depth = warp_bilinear(depth_j, reprojection.flow);  // Z_j' at p_i'
  std::vector<float> m_dc(reprojection.flow.num_pixels());
  depth_consistency_map(warped_depth.image.data, reprojection.depth_z_in_j, m_dc);

  // Pixels whose whole SSIM window (radius 5) is in frame j.
  int checked = 0;
  for (int y = 5; y < cam.height - 5; ++y)
    for (int x = 5; x < cam.width - 5; ++x) {
      bool window_valid = true;
      for (int dy = -5; dy <= 5 && window_valid; ++dy)
        for (int dx = -5; dx <= 5; ++dx) window_valid = window_valid && reprojection.flow.is_valid(x + dx, y + dy);
      if (!window_valid) continue;
      ++checked;
      const std::size_t k = reprojection.flow.index(x, y);
      // 0.02: bilinear resampling of a texture with a period of ~20 px.
      EXPECT_LT(m_ssim.data[k], 0.02f) << x << "," << y;
      EXPECT_LT(m_dc[k], 1e-4f);  // a plane: bilinear depth is exact up to float32 rounding
    }
  EXPECT_GT(checked, 1000);
  const MaskResult kept = combine_masks(m_ssim.data.size(), MaskInputs{}
                                                                 .with(Mask::kSsim, m_ssim.data)
                                                                 .with(Mask::kDc, m_dc)
                                                                 .with_in_frame(reprojection.flow.valid));
  EXPECT_GT(kept.num_valid, static_cast<std::size_t>(checked));

  // The flow reversed (a sign error) does not carry the image: most labels are rejected.
  FlowField wrong = reprojection.flow;
  for (float& f : wrong.uv) f = -f;
  const WarpResult bad = warp_bilinear(rgb_j, wrong);
  const ImageF m_bad = ssim_error_map(ssim(rgb_i, bad.image).map);
  const MaskResult rejected = combine_masks(m_bad.data.size(),
                                               MaskInputs{}.with(Mask::kSsim, m_bad.data).with_in_frame(bad.valid));
  EXPECT_LT(rejected.num_valid, kept.num_valid / 4);
}

}  // namespace
}  // namespace adf::bake
