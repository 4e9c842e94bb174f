#pragma once
// Exact labels of one pair from the scene's true geometry (docs/audit.md).
//
// For pixel (x, y) of frame i, centre p = (x + 0.5, y + 0.5):
//  - depth_z: the first hit of the ray from camera i's centre through p (Embree), as a z-depth
//    in camera i (the ray direction has z = 1 in camera i, so t_ray = depth_z); inf on a miss;
//  - flow: X = that hit point, p' = camera_j.project(cam_from_world_j * X), flow_px = p' - p
//    (computed in double from the hit's float t_ray); the flow's valid mask is 1 where there is
//    a surface, whatever happens in frame j;
//  - visible_in_j: X lies in front of camera j, p' inside [0, W_j) x [0, H_j), and the segment
//    from camera j's centre to X hits nothing before (1 - visibility_rel_tolerance) of its length.
// Cameras are pinhole (the dataset's K_i, K_j); frames are the dataset's world frame.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "adf/bake/flow_field.h"
#include "adf/core/camera.h"
#include "adf/core/pose.h"
#include "adf/geometry/embree_scene.h"

namespace adf::audit {

struct TruthOptions {
  // An occluder must lie at least this share of the camera-j-to-point distance in front of the
  // point. The hit point is computed from a float32 t_ray (relative error ~1e-6 of the
  // distance); along a ray from camera j that grazes the point's own surface at angle g that
  // error becomes ~1e-6 / sin(g) of the distance, so 1e-3 tolerates self-hits down to grazing
  // angles of ~0.1 deg, while an occluder closer than 0.1 % of the distance to the point is a
  // sub-millimetre ledge at scene scales of metres that no flow label can resolve.
  double visibility_rel_tolerance = 1e-3;
  void check() const;  // InputError unless in (0, 0.5)
};

struct TrueLabels {
  int width = 0, height = 0;
  std::vector<float> depth_z;              // per pixel of frame i; inf where the ray misses
  bake::FlowField flow;                    // valid = a true surface (has_surface)
  std::vector<std::uint8_t> visible_in_j;  // 1 = truly visible in frame j (see above)

  bool has_surface(std::size_t pixel) const { return flow.valid[pixel] != 0; }
};

// Parallel over rows, deterministic.
TrueLabels compute_true_labels(const EmbreeScene& scene, const Camera& camera_i, const Camera& camera_j,
                               const Rigid3d& cam_from_world_i, const Rigid3d& cam_from_world_j,
                               const TruthOptions& options = {});

// The truth mesh of SCENE: SCENE/mesh.ply when SCENE is a folder, else SCENE itself (.ply/.obj).
// InputError naming the path when it is missing or the mesh has no triangles.
std::filesystem::path resolve_truth_mesh(const std::filesystem::path& scene);

}  // namespace adf::audit
