#include "adf/audit/true_labels.h"

#include <cmath>
#include <limits>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/geometry/mesh_io.h"

namespace adf::audit {

void TruthOptions::check() const {
  if (!(visibility_rel_tolerance > 0.0 && visibility_rel_tolerance < 0.5))
    throw_input_error("audit options", "visibility_rel_tolerance", "expected a value in (0, 0.5)");
}

TrueLabels compute_true_labels(const EmbreeScene& scene, const Camera& camera_i, const Camera& camera_j,
                               const Rigid3d& cam_from_world_i, const Rigid3d& cam_from_world_j,
                               const TruthOptions& options) {
  options.check();
  const int w = camera_i.width, h = camera_i.height;
  TrueLabels t;
  t.width = w;
  t.height = h;
  t.depth_z.assign(static_cast<std::size_t>(w) * h, std::numeric_limits<float>::infinity());
  t.flow = bake::FlowField(w, h, true);
  t.visible_in_j.assign(static_cast<std::size_t>(w) * h, 0);

  const Rigid3d world_from_cam_i = cam_from_world_i.inverse();
  const Eigen::Vector3d centre_i = camera_center(cam_from_world_i);
  const Eigen::Vector3d centre_j = camera_center(cam_from_world_j);
  const Eigen::Vector3f origin_i = centre_i.cast<float>(), origin_j = centre_j.cast<float>();
  const float t_far_visible = static_cast<float>(1.0 - options.visibility_rel_tolerance);

  parallel_for(0, h, 1, [&](std::int64_t row) {
    const int y = static_cast<int>(row);
    std::vector<MeshRay> rays(static_cast<std::size_t>(w));
    std::vector<Hit> hits(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x) {
      // Direction with z = 1 in camera i, rotated into the world frame: t_ray = depth_z.
      rays[x].origin = origin_i;
      rays[x].direction = (world_from_cam_i.rotation * camera_i.pixel_center_ray(x, y)).cast<float>();
    }
    scene.intersect(rays, hits);

    std::vector<MeshRay> to_point;
    std::vector<int> to_point_x;
    for (int x = 0; x < w; ++x) {
      const std::size_t p = t.flow.index(x, y);
      if (!hits[x].hit()) {
        t.flow.valid[p] = 0;
        continue;
      }
      t.depth_z[p] = hits[x].t;
      const Eigen::Vector3d x_in_cam_i = camera_i.pixel_center_ray(x, y) * static_cast<double>(hits[x].t);
      const Eigen::Vector3d x_in_world = world_from_cam_i * x_in_cam_i;
      const Eigen::Vector3d x_in_cam_j = cam_from_world_j * x_in_world;
      if (!(x_in_cam_j.z() > 0.0)) continue;  // behind camera j: flow 0, not visible
      const Eigen::Vector2d target = camera_j.project(x_in_cam_j);
      t.flow.set(x, y, static_cast<float>(target.x() - (x + 0.5)), static_cast<float>(target.y() - (y + 0.5)));
      if (!(target.x() >= 0.0 && target.y() >= 0.0 && target.x() < camera_j.width && target.y() < camera_j.height))
        continue;
      MeshRay r;
      r.origin = origin_j;
      r.direction = (x_in_world - centre_j).cast<float>();  // t_ray = 1 at the point
      r.t_far = t_far_visible;
      to_point.push_back(r);
      to_point_x.push_back(x);
    }
    std::vector<std::uint8_t> blocked(to_point.size());
    scene.occluded(to_point, blocked);
    for (std::size_t k = 0; k < to_point.size(); ++k)
      t.visible_in_j[t.flow.index(to_point_x[k], y)] = blocked[k] ? 0 : 1;
  });
  return t;
}

std::filesystem::path resolve_truth_mesh(const std::filesystem::path& scene) {
  namespace fs = std::filesystem;
  if (!fs::exists(scene)) throw_input_error(scene.string(), "--truth", "no such scene folder or mesh file");
  const fs::path mesh = fs::is_directory(scene) ? scene / "mesh.ply" : scene;
  if (!fs::exists(mesh))
    throw_input_error(mesh.string(), "mesh", "missing: expected an adf synth scene folder with mesh.ply, or a .ply/.obj mesh");
  return mesh;
}

}  // namespace adf::audit
