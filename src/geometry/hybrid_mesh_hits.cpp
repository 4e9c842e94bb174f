#include "hybrid_mesh_hits.h"

#include <utility>
#include <vector>

#include "adf/geometry/embree_scene.h"

namespace adf {

MeshHitFinder::MeshHitFinder(std::shared_ptr<const EmbreeScene> scene) : scene_(std::move(scene)) {}
MeshHitFinder::~MeshHitFinder() = default;
MeshHitFinder::MeshHitFinder(MeshHitFinder&&) noexcept = default;
MeshHitFinder& MeshHitFinder::operator=(MeshHitFinder&&) noexcept = default;

int MeshHitFinder::num_triangles() const { return scene_->num_triangles(); }

void MeshHitFinder::first_hits(int n, const float* origins, const float* dirs, float t_near, float t_far,
                               float* t_hit) const {
  thread_local std::vector<MeshRay> rays;
  thread_local std::vector<Hit> hits;
  rays.resize(static_cast<size_t>(n));
  hits.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    MeshRay& r = rays[static_cast<size_t>(i)];
    r.origin = Eigen::Vector3f(origins[3 * i], origins[3 * i + 1], origins[3 * i + 2]);
    r.direction = Eigen::Vector3f(dirs[3 * i], dirs[3 * i + 1], dirs[3 * i + 2]);
    r.t_near = t_near;
    r.t_far = t_far;
  }
  scene_->intersect(std::span<const MeshRay>(rays), std::span<Hit>(hits));
  for (int i = 0; i < n; ++i) t_hit[i] = hits[static_cast<size_t>(i)].t;
}

}  // namespace adf
