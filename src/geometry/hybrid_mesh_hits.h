#pragma once
// Private to hybrid_renderer.cpp: Embree first hits of many rays given as plain arrays (the
// layout the wavefront tiles keep), through EmbreeScene.
#include <memory>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

class EmbreeScene;

class MeshHitFinder {
 public:
  explicit MeshHitFinder(std::shared_ptr<const EmbreeScene> scene);
  ~MeshHitFinder();
  MeshHitFinder(MeshHitFinder&&) noexcept;
  MeshHitFinder& operator=(MeshHitFinder&&) noexcept;

  int num_triangles() const;
  // t_hit[i]: first hit with t in [t_near, t_far] of origins[3i..] + t dirs[3i..], +inf on a miss.
  void first_hits(int n, const float* origins, const float* dirs, float t_near, float t_far, float* t_hit) const;

 private:
  std::shared_ptr<const EmbreeScene> scene_;
};

}  // namespace adf
