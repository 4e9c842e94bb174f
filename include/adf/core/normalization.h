#pragma once
// The scene normalisation: a similarity work_from_world that takes the input world frame to
// the field's working frame, recorded so that every output (poses, depth, meshes) can be given
// back in the input's own frame and units.
//
// Working frame: the focus point of the cameras goes to the origin, and the scale makes the
// farthest camera lie at distance 1 (scale 1 when every camera sits on the focus point). The
// rotation is the identity. The region of interest is the unit ball; everything beyond is
// background, which the field represents with a mip-NeRF 360 contraction.
//
// Focus point, in this order:
//  1. the least-squares closest point to all optical axes (the camera z axes in the world),
//     when the axes are spread (the smallest eigenvalue of mean(I - d d^T) is at least 0.05,
//     i.e. the axes do not all lie within about 13 degrees of one direction) and the point
//     lies in front of at least half of the cameras: an inward-looking capture;
//  2. else, when the scene has sparse points, their per-axis median (a forward-facing capture
//     whose axes are nearly parallel: the points say where the content is);
//  3. else the mean of the camera centres.
#include "adf/core/pose.h"
#include "adf/core/scene.h"

namespace adf {

Eigen::Vector3d compute_focus_point(const Scene& scene);  // world frame; zero without views
Sim3d compute_work_from_world(const Scene& scene);

struct SceneBoundsSummary {
  Eigen::Vector3d camera_min = Eigen::Vector3d::Zero();  // camera centres, world frame
  Eigen::Vector3d camera_max = Eigen::Vector3d::Zero();
  Eigen::Vector3d focus_point = Eigen::Vector3d::Zero();  // compute_focus_point, world frame
  double camera_radius = 0.0;               // farthest camera from the focus point, world units
  bool has_points = false;
  // 1st / 99th percentile per axis (nearest rank: sorted[round(q (n - 1))]), world frame;
  // zero when there are no points.
  Eigen::Vector3d points_min = Eigen::Vector3d::Zero(), points_max = Eigen::Vector3d::Zero();
};
SceneBoundsSummary summarize_bounds(const Scene& scene);

}  // namespace adf
