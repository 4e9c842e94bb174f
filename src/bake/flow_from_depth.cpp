#include "adf/bake/flow_from_depth.h"

#include <cmath>
#include <limits>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::bake {

DepthReprojection flow_from_depth(std::span<const float> depth_z_i, const Camera& camera_i,
                                  const Camera& camera_j, const Rigid3d& cam_from_world_i,
                                  const Rigid3d& cam_from_world_j) {
  const int w = camera_i.width, h = camera_i.height;
  ADF_CHECK(w > 0 && h > 0, "camera i has no pixels");
  ADF_CHECK(camera_j.width > 0 && camera_j.height > 0, "camera j has no pixels");
  ADF_CHECK(depth_z_i.size() == static_cast<std::size_t>(w) * h, "depth size differs from camera i's");

  DepthReprojection out;
  out.flow = FlowField(w, h, true);
  out.depth_z_in_j.assign(out.flow.num_pixels(), 0.0f);
  out.tau.assign(out.flow.num_pixels(), 0.0f);
  const Rigid3d cam_j_from_cam_i = cam_from_world_j * cam_from_world_i.inverse();
  const double w_j = camera_j.width, h_j = camera_j.height;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

  parallel_for(0, h, 4, [&](std::int64_t y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const double depth_z = depth_z_i[i];
      float* flow_px = out.flow.uv.data() + 2 * i;
      flow_px[0] = flow_px[1] = 0.0f;
      out.flow.valid[i] = 0;
      if (!std::isfinite(depth_z) || depth_z <= 0.0) {
        out.depth_z_in_j[i] = out.tau[i] = kNaN;
        continue;
      }
      const Eigen::Vector2d p(x + 0.5, static_cast<double>(y) + 0.5);
      const Eigen::Vector3d x_in_cam_i = camera_i.unproject(p) * depth_z;
      const Eigen::Vector3d x_in_cam_j = cam_j_from_cam_i * x_in_cam_i;
      const double depth_z_in_j = x_in_cam_j.z();
      out.depth_z_in_j[i] = static_cast<float>(depth_z_in_j);
      out.tau[i] = static_cast<float>(depth_z_in_j / depth_z);
      if (!(depth_z_in_j > 0.0)) continue;
      const Eigen::Vector2d p_in_j = camera_j.project(x_in_cam_j);
      if (!p_in_j.allFinite()) continue;
      flow_px[0] = static_cast<float>(p_in_j.x() - p.x());
      flow_px[1] = static_cast<float>(p_in_j.y() - p.y());
      const bool in_frame = p_in_j.x() >= 0.0 && p_in_j.x() < w_j && p_in_j.y() >= 0.0 && p_in_j.y() < h_j;
      out.flow.valid[i] = in_frame ? 1 : 0;
    }
  });
  return out;
}

DepthReprojection flow_from_depth(const ImageF& depth_z_i, const Camera& camera_i, const Camera& camera_j,
                                  const Rigid3d& cam_from_world_i, const Rigid3d& cam_from_world_j) {
  ADF_CHECK(depth_z_i.width == camera_i.width && depth_z_i.height == camera_i.height,
            "depth image size differs from camera i's");
  if (depth_z_i.channels == 1)
    return flow_from_depth(std::span<const float>(depth_z_i.data), camera_i, camera_j, cam_from_world_i,
                           cam_from_world_j);
  const int z = depth_z_i.channel("Z");
  ADF_CHECK(z >= 0, "multi-channel depth image without a channel named Z");
  std::vector<float> depth(static_cast<std::size_t>(depth_z_i.width) * depth_z_i.height);
  for (std::size_t i = 0; i < depth.size(); ++i) depth[i] = depth_z_i.data[i * depth_z_i.channels + z];
  return flow_from_depth(std::span<const float>(depth), camera_i, camera_j, cam_from_world_i, cam_from_world_j);
}

}  // namespace adf::bake
