#pragma once
// Distances between triangle meshes, for judging an extracted mesh against a ground-truth one.
//
// Point-to-surface distance: the Euclidean distance from a point to the nearest point of a
// mesh's triangles (unsigned; a CGAL AABB tree behind a pimpl). Both meshes must be in the
// same frame and units; every figure below is in those units unless it says "share".
//
// Chamfer figures of an extracted mesh E against the true mesh G (compare_meshes):
//  - accuracy: E's vertices -> G (the surface the mesh claims is really there), and points
//    sampled area-uniformly on E -> G (the same without the vertex density's bias);
//  - completeness: points sampled on G -> E, and the coverage of G: the share of those points
//    within coverage_tolerance of E.
// A region (an axis-aligned box, e.g. the meshed working box [-1,1]^3 mapped to the mesh
// frame) restricts both sides to what extraction could produce: the points of E and G outside
// it are not scored, and the scene extent is the bounding-box diagonal of G's samples inside it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

// `count` points on the mesh's triangles, uniform by area (seeded: the same seed gives the same
// points). Degenerate triangles get none. Empty when the mesh has no area.
std::vector<Eigen::Vector3f> sample_surface(const TriangleMesh& mesh, int count, std::uint32_t seed);

class MeshDistance {
 public:
  // Builds the tree over the target's triangles (degenerate ones dropped). Throws InputError
  // when no triangle has area.
  explicit MeshDistance(const TriangleMesh& target);
  ~MeshDistance();
  MeshDistance(MeshDistance&&) noexcept;
  MeshDistance& operator=(MeshDistance&&) noexcept;
  MeshDistance(const MeshDistance&) = delete;
  MeshDistance& operator=(const MeshDistance&) = delete;

  // Distance of one point to the target surface. Thread-safe.
  double distance(const Eigen::Vector3f& point) const;
  // Distances of many points (thread-parallel, deterministic).
  std::vector<double> distances(std::span<const Eigen::Vector3f> points) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DistanceSummary {
  std::int64_t count = 0;  // points scored
  double mean = 0.0, median = 0.0, p90 = 0.0, max = 0.0;
};
// Nearest-rank statistics (sorted[round(q (n - 1))]); all zero for no values.
DistanceSummary summarize_distances(std::vector<double> values);

struct MeshComparisonOptions {
  int samples = 200000;             // points sampled on each mesh
  std::uint32_t seed = 1;
  // Coverage tolerance as a share of the scene extent (> 0). 0.01: the accuracy target.
  double coverage_tolerance_share = 0.01;
  Eigen::AlignedBox3f region;       // empty (the default): everywhere

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

struct MeshComparison {
  double extent = 0.0;               // bounding-box diagonal of the true samples scored
  DistanceSummary vertices_to_true;  // extracted vertices -> true surface
  DistanceSummary samples_to_true;   // extracted surface samples -> true surface (accuracy)
  DistanceSummary true_to_extracted; // true surface samples -> extracted surface (completeness)
  double coverage = 0.0;             // share of true samples within the tolerance of the extracted mesh
  double coverage_tolerance = 0.0;   // the tolerance used (mesh units)
  // Two-way Chamfer distance: (samples_to_true.mean + true_to_extracted.mean) / 2.
  double chamfer() const { return 0.5 * (samples_to_true.mean + true_to_extracted.mean); }
};

// Throws InputError when either mesh has no area, or no true sample lies in the region.
MeshComparison compare_meshes(const TriangleMesh& extracted, const TriangleMesh& truth,
                              const MeshComparisonOptions& options = {});

}  // namespace adf
