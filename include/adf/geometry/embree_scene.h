#pragma once
// Ray queries against a triangle mesh through Embree (kept behind a pimpl). Rays are
// origin + t_ray * direction; the direction need not be unit length, and t_ray is measured in
// units of its length (a camera ray with direction z = 1 in the camera frame gives t_ray =
// depth_z). Queries are const and safe to run concurrently from many threads.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

struct MeshRay {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();
  float t_near = 0.0f;
  float t_far = std::numeric_limits<float>::infinity();
};

struct Hit {
  float t = std::numeric_limits<float>::infinity();  // t_ray of the first hit; inf on a miss
  int prim_id = -1;                                   // triangle index, -1 on a miss
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();   // unit geometric normal of the triangle,
                                                      // normalize((v1 - v0) x (v2 - v0))
  float u = 0.0f, v = 0.0f;  // barycentrics: point = (1 - u - v) v0 + u v1 + v v2

  bool hit() const { return prim_id >= 0; }
};

class EmbreeScene {
 public:
  // Copies the mesh's vertices and triangles (the mesh may be dropped afterwards) and builds
  // the BVH. Throws std::runtime_error when Embree reports an error.
  explicit EmbreeScene(const TriangleMesh& mesh);
  ~EmbreeScene();
  EmbreeScene(EmbreeScene&&) noexcept;
  EmbreeScene& operator=(EmbreeScene&&) noexcept;
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  int num_triangles() const;

  // First hit with t_ray in [t_near, t_far].
  Hit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near = 0.0f,
                float t_far = std::numeric_limits<float>::infinity()) const;
  // Whether anything is hit with t_ray in [t_near, t_far].
  bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near = 0.0f,
                float t_far = std::numeric_limits<float>::infinity()) const;

  // Batched queries for coherent rays (e.g. one image row): hits[i] / occluded[i] answer rays[i].
  // Same answers as the single-ray queries; the caller parallelises over batches.
  void intersect(std::span<const MeshRay> rays, std::span<Hit> hits) const;
  void occluded(std::span<const MeshRay> rays, std::span<std::uint8_t> occluded) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adf
