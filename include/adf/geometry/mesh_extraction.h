#pragma once
// Density field -> triangle mesh: sample the density on a lattice over an axis-aligned box,
// marching cubes at a density threshold (marching_cubes.h), cleanup (mesh_cleanup.h), optional
// decimation (mesh_decimate.h), optional vertex colours. Everything is in the caller's frame:
// the box, the positions passed to the callbacks and the output vertices. The field is reached
// only through callbacks, so this stage does not depend on how it is represented.
//
// The surface is {sigma = density_threshold}; triangles face toward decreasing density
// (outward from matter). Surfaces crossing the box faces are cut open there.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

// Writes sigma[i] (density, 1 / caller-frame units) at xyz[3i .. 3i+2] for i < n. Called
// concurrently from several threads (batches of up to ExtractionOptions::batch_size): must be
// thread-safe, and must give a point the same value whatever batch it comes in.
using DensityFn = std::function<void(const float* xyz, int n, float* sigma)>;

// Writes rgb[3i .. 3i+2] in [0, 1] for the vertex at xyz[3i .. 3i+2]. Same threading as DensityFn.
using VertexColorFn = std::function<void(const float* xyz, int n, float* rgb)>;

// Conservative coarse occupancy: returns false only when no point of the closed box
// [block_min, block_max] can have density above the threshold (e.g. an occupancy grid's cells
// overlapping the box are all empty). Called once per block of occupancy_block_cells^3 lattice
// cells, concurrently: must be thread-safe. Density is evaluated only at lattice samples that
// are corners of cells in occupied blocks; every other sample is taken as density 0. When the
// answers are conservative the mesh is exactly the unrestricted one; where they are not, the
// surface is closed off along the block faces.
using OccupancyFn = std::function<bool(const Eigen::Vector3f& block_min, const Eigen::Vector3f& block_max)>;

// Called from the calling thread with the stage ("density", "cleanup", "decimate", "color")
// and the fraction of that stage done, in [0, 1].
using ExtractionProgressFn = std::function<void(std::string_view stage, double fraction)>;

struct ExtractionCallbacks {
  OccupancyFn occupied;         // empty: every block is occupied
  VertexColorFn vertex_color;   // empty: the mesh has no colours
  ExtractionProgressFn progress;  // empty: silent
};

struct ExtractionOptions {
  int resolution = 256;  // lattice cells along the box's longest axis, in [2, 2048]; the other
                         // axes get the same cell size, rounded up to whole cells
  // Iso level on sigma (1 / caller-frame units): a ray crossing 0.1 units of density 10 keeps
  // exp(-1) = 37% of its light, i.e. at this threshold a slab a few cells thick (in a unit-sized
  // scene at resolution 256) is already mostly opaque. Must be > 0 (unevaluated samples are 0).
  float density_threshold = 10.0f;
  double min_component_fraction = 0.05;  // drop pieces with fewer faces than this fraction of the largest
  int keep_largest = 0;                  // keep at most this many pieces (0 = no limit)
  std::size_t target_faces = 0;          // decimate to about this many faces (0 = no decimation)
  double max_normal_deviation_deg = 60.0;  // decimation: largest face normal rotation per collapse
  int occupancy_block_cells = 8;         // cells per side of an occupancy block, in [1, 256]
  int batch_size = 4096;                 // positions per callback call, >= 1
  std::string source = "density field";  // names the input in errors (e.g. the model path)
  bool allow_empty = false;  // no surface at all: return an empty mesh instead of throwing

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

struct ExtractionStats {
  Eigen::Vector3i num_samples = Eigen::Vector3i::Zero();  // lattice samples per axis
  Eigen::Vector3f cell_size = Eigen::Vector3f::Zero();    // lattice spacing per axis
  std::int64_t density_evaluations = 0;  // positions passed to the density callback
  std::int64_t occupied_blocks = 0, total_blocks = 0;
  std::size_t marching_cubes_faces = 0;  // before cleanup
  std::size_t degenerate_faces_removed = 0;
  std::size_t components_removed = 0;
  std::size_t faces_removed_with_components = 0;
  std::size_t final_faces = 0;
};

// The mesh of the iso-surface in the box [box_min, box_max]. Throws adf::InputError naming
// options.source when the box is empty, the density is NaN somewhere, or there is no surface
// at all (nothing, or everything, above the threshold) unless options.allow_empty.
TriangleMesh extract_mesh(const DensityFn& density, const Eigen::Vector3f& box_min, const Eigen::Vector3f& box_max,
                          const ExtractionOptions& options, const ExtractionCallbacks& callbacks = {},
                          ExtractionStats* stats = nullptr);

}  // namespace adf
