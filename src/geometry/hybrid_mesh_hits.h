#pragma once
// Private to hybrid_renderer.cpp: Embree first hits behind plain arrays. embree_scene.h and
// core/rays.h both declare adf::Ray, so no translation unit can include both; this file is
// the one that talks to EmbreeScene.
#include <memory>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

class EmbreeScene;

class MeshHitFinder {
 public:
  explicit MeshHitFinder(const TriangleMesh& mesh);
  ~MeshHitFinder();
  MeshHitFinder(MeshHitFinder&&) noexcept;
  MeshHitFinder& operator=(MeshHitFinder&&) noexcept;

  int num_triangles() const;
  // t_hit[i]: first hit with t in [t_near, t_far] of origins[3i..] + t dirs[3i..], +inf on a miss.
  void first_hits(int n, const float* origins, const float* dirs, float t_near, float t_far, float* t_hit) const;

 private:
  std::unique_ptr<EmbreeScene> scene_;
};

}  // namespace adf
