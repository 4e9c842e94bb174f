#pragma once
// Optical flow and scene-flow depth change induced by camera motion over a static scene
// (the paper's Eq. 7-8): each pixel centre of frame i is lifted to 3D with its z-depth, moved
// into camera j and projected there.
//
// For pixel (u, v) of frame i with centre p = (u + 0.5, v + 0.5):
//   x_in_cam_i = camera_i.unproject(p) * depth_z_i(u, v)        (unproject gives z = 1)
//   x_in_cam_j = cam_from_world_j * cam_from_world_i^-1 * x_in_cam_i
//   depth_z_in_j = x_in_cam_j.z                                    (the paper's Z_i')
//   p' = camera_j.project(x_in_cam_j), flow_px = p' - p             (lens distortion included)
//   tau = depth_z_in_j / depth_z_i                                  (depth-change ratio)
// Valid when depth_z_i is finite and > 0, depth_z_in_j > 0 and p' lies in [0, W_j) x [0, H_j).
// Where depth_z_i is not finite or <= 0: flow 0, depth_z_in_j and tau NaN. Where the point is
// behind camera j (depth_z_in_j <= 0): flow 0, depth_z_in_j and tau as computed. Where p' is out
// of frame j the flow, depth and tau are kept (they are geometrically meaningful) but invalid.
// Computed in double per pixel, stored as float; parallel over rows, deterministic.
#include <span>
#include <vector>

#include "adf/bake/flow_field.h"
#include "adf/core/camera.h"
#include "adf/core/image.h"
#include "adf/core/pose.h"

namespace adf::bake {

struct DepthReprojection {
  FlowField flow;                   // frame i -> j, with its valid mask (always present)
  std::vector<float> depth_z_in_j;  // Z_i': z-depth of frame i's point in camera j, per pixel of i
  std::vector<float> tau;           // Z_i' / Z_i, per pixel of i
};

// depth_z_i: camera_i.width * camera_i.height z-depths, row-major.
DepthReprojection flow_from_depth(std::span<const float> depth_z_i, const Camera& camera_i,
                                  const Camera& camera_j, const Rigid3d& cam_from_world_i,
                                  const Rigid3d& cam_from_world_j);
// depth_z_i: a 1-channel image, or the channel named "Z" of a multi-channel one; its size must
// be camera_i's.
DepthReprojection flow_from_depth(const ImageF& depth_z_i, const Camera& camera_i, const Camera& camera_j,
                                  const Rigid3d& cam_from_world_i, const Rigid3d& cam_from_world_j);

}  // namespace adf::bake
