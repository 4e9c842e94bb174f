#include "adf/geometry/mesh_extraction.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/geometry/marching_cubes.h"
#include "adf/geometry/mesh_cleanup.h"
#include "adf/geometry/mesh_decimate.h"

namespace adf {
namespace {

constexpr const char* kOptionsName = "mesh extraction options";

std::string format_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

std::string format_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "[%g, %g] x [%g, %g] x [%g, %g]", static_cast<double>(lo.x()),
                static_cast<double>(hi.x()), static_cast<double>(lo.y()), static_cast<double>(hi.y()),
                static_cast<double>(lo.z()), static_cast<double>(hi.z()));
  return buffer;
}

std::string format_point(const Eigen::Vector3f& p) {
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "(%g, %g, %g)", static_cast<double>(p.x()), static_cast<double>(p.y()),
                static_cast<double>(p.z()));
  return buffer;
}

// Cells of size longest_extent / resolution, rounded up to whole cells on the shorter axes and
// stretched to fit the box exactly.
SampleLattice lattice_for_box(const Eigen::Vector3f& box_min, const Eigen::Vector3f& box_max, int resolution) {
  const Eigen::Vector3d extent = (box_max - box_min).cast<double>();
  const double cell = extent.maxCoeff() / resolution;
  SampleLattice lattice;
  lattice.origin = box_min;
  for (int a = 0; a < 3; ++a) {
    const int cells = std::max(1, static_cast<int>(std::ceil(extent[a] / cell - 1e-6)));
    lattice.num_points[a] = cells + 1;
    lattice.spacing[a] = static_cast<float>(extent[a] / cells);
  }
  return lattice;
}

// Which lattice samples are corners of cells in occupied blocks.
class OccupancyMask {
 public:
  OccupancyMask(const SampleLattice& lattice, int block_cells, const OccupancyFn& occupied) : block_cells_(block_cells) {
    for (int a = 0; a < 3; ++a) blocks_[a] = (lattice.num_points[a] - 1 + block_cells - 1) / block_cells;
    occupied_.assign(static_cast<std::size_t>(blocks_.prod()), 1);
    if (occupied) {
      const Eigen::Vector3i cells = lattice.num_points - Eigen::Vector3i::Ones();
      parallel_for(0, static_cast<std::int64_t>(occupied_.size()), 16, [&](std::int64_t b) {
        const Eigen::Vector3i block(static_cast<int>(b % blocks_.x()), static_cast<int>((b / blocks_.x()) % blocks_.y()),
                                    static_cast<int>(b / (std::int64_t{blocks_.x()} * blocks_.y())));
        const Eigen::Vector3i lo = block * block_cells;
        const Eigen::Vector3i hi = ((block + Eigen::Vector3i::Ones()) * block_cells).cwiseMin(cells);
        occupied_[static_cast<std::size_t>(b)] =
            occupied(lattice.point(lo.x(), lo.y(), lo.z()), lattice.point(hi.x(), hi.y(), hi.z())) ? 1 : 0;
      });
    }
  }

  std::int64_t total_blocks() const { return static_cast<std::int64_t>(occupied_.size()); }
  std::int64_t occupied_blocks() const { return std::count(occupied_.begin(), occupied_.end(), std::uint8_t{1}); }

  // needed[i + nx * j] = whether sample (i, j, k) must be evaluated.
  void layer(int k, const Eigen::Vector3i& num_points, std::vector<std::uint8_t>& needed) const {
    const int nx = num_points.x(), ny = num_points.y();
    const auto [z_lo, z_hi] = blocks_of(k, 2);
    std::vector<std::uint8_t> column(static_cast<std::size_t>(blocks_.x() * blocks_.y()));
    for (int by = 0; by < blocks_.y(); ++by)
      for (int bx = 0; bx < blocks_.x(); ++bx)
        column[static_cast<std::size_t>(bx + blocks_.x() * by)] = at(bx, by, z_lo) | at(bx, by, z_hi);
    needed.resize(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
    for (int j = 0; j < ny; ++j) {
      const auto [y_lo, y_hi] = blocks_of(j, 1);
      for (int i = 0; i < nx; ++i) {
        const auto [x_lo, x_hi] = blocks_of(i, 0);
        auto col = [&](int bx, int by) { return column[static_cast<std::size_t>(bx + blocks_.x() * by)]; };
        needed[static_cast<std::size_t>(i + nx * j)] = col(x_lo, y_lo) | col(x_hi, y_lo) | col(x_lo, y_hi) | col(x_hi, y_hi);
      }
    }
  }

 private:
  // The (one or two) blocks along `axis` whose closed extent holds sample index p.
  std::pair<int, int> blocks_of(int p, int axis) const {
    const int hi = std::min(p / block_cells_, blocks_[axis] - 1);
    const int lo = (p % block_cells_ == 0 && p > 0) ? p / block_cells_ - 1 : hi;
    return {lo, hi};
  }
  std::uint8_t at(int bx, int by, int bz) const {
    return occupied_[static_cast<std::size_t>(bx + std::int64_t{blocks_.x()} * (by + std::int64_t{blocks_.y()} * bz))];
  }

  int block_cells_;
  Eigen::Vector3i blocks_ = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> occupied_;
};

// Evaluates the density at the given samples of layer k in parallel batches: out[s] for indices[s].
void evaluate_density(const SampleLattice& lattice, int k, const std::vector<int>& indices, int batch_size,
                      const DensityFn& density, std::vector<float>& out) {
  const int nx = lattice.num_points.x();
  const std::int64_t n = static_cast<std::int64_t>(indices.size());
  const std::int64_t batches = (n + batch_size - 1) / batch_size;
  out.resize(static_cast<std::size_t>(n));
  parallel_for(0, batches, 1, [&](std::int64_t b) {
    const std::int64_t begin = b * batch_size, end = std::min(n, begin + batch_size);
    std::vector<float> xyz(static_cast<std::size_t>(3 * (end - begin)));
    for (std::int64_t s = begin; s < end; ++s) {
      const int index = indices[static_cast<std::size_t>(s)];
      const Eigen::Vector3f p = lattice.point(index % nx, index / nx, k);
      std::copy(p.data(), p.data() + 3, xyz.begin() + 3 * (s - begin));
    }
    density(xyz.data(), static_cast<int>(end - begin), out.data() + begin);
  });
}

void add_colors(TriangleMesh& mesh, const VertexColorFn& color, int batch_size) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "vertices are passed to the callback as packed xyz");
  const std::int64_t n = static_cast<std::int64_t>(mesh.num_vertices());
  std::vector<float> rgb(static_cast<std::size_t>(3 * n));
  const std::int64_t batches = (n + batch_size - 1) / batch_size;
  parallel_for(0, batches, 1, [&](std::int64_t b) {
    const std::int64_t begin = b * batch_size, end = std::min(n, begin + batch_size);
    color(mesh.vertices[static_cast<std::size_t>(begin)].data(), static_cast<int>(end - begin), rgb.data() + 3 * begin);
  });
  mesh.colors.resize(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.colors.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      const float value = rgb[3 * v + static_cast<std::size_t>(c)];
      mesh.colors[v][c] = std::isnan(value) ? 0.0f : std::clamp(value, 0.0f, 1.0f);
    }
  }
}

}  // namespace

void ExtractionOptions::check() const {
  if (resolution < 2 || resolution > 2048)
    throw_input_error(kOptionsName, "resolution", "expected 2..2048 cells along the longest axis, got " + std::to_string(resolution));
  if (!(std::isfinite(density_threshold) && density_threshold > 0.0f))
    throw_input_error(kOptionsName, "density_threshold",
                      "expected a finite density > 0, got " + format_number(static_cast<double>(density_threshold)));
  CleanupOptions{min_component_fraction, keep_largest, true}.check();
  if (target_faces > 0) DecimateOptions{target_faces, max_normal_deviation_deg}.check();
  if (occupancy_block_cells < 1 || occupancy_block_cells > 256)
    throw_input_error(kOptionsName, "occupancy_block_cells", "expected 1..256, got " + std::to_string(occupancy_block_cells));
  if (batch_size < 1) throw_input_error(kOptionsName, "batch_size", "expected >= 1, got " + std::to_string(batch_size));
}

TriangleMesh extract_mesh(const DensityFn& density, const Eigen::Vector3f& box_min, const Eigen::Vector3f& box_max,
                          const ExtractionOptions& options, const ExtractionCallbacks& callbacks,
                          ExtractionStats* stats_out) {
  options.check();
  ADF_CHECK(static_cast<bool>(density), "extract_mesh: no density callback");
  if (!(box_min.allFinite() && box_max.allFinite() && (box_min.array() < box_max.array()).all()))
    throw_input_error(options.source, "box", "expected min < max on every axis, got " + format_box(box_min, box_max));
  auto progress = [&](std::string_view stage, double fraction) {
    if (callbacks.progress) callbacks.progress(stage, fraction);
  };

  ExtractionStats stats;
  const SampleLattice lattice = lattice_for_box(box_min, box_max, options.resolution);
  stats.num_samples = lattice.num_points;
  stats.cell_size = lattice.spacing;
  const OccupancyMask occupancy(lattice, options.occupancy_block_cells, callbacks.occupied);
  stats.total_blocks = occupancy.total_blocks();
  stats.occupied_blocks = occupancy.occupied_blocks();

  const float iso = options.density_threshold;
  bool any_above = false, any_below = false;
  std::vector<std::uint8_t> needed;
  std::vector<int> indices;
  std::vector<float> sigma;
  const int nz = lattice.num_points.z();
  TriangleMesh mesh = marching_cubes(lattice, iso, [&](int k, std::span<float> values) {
    occupancy.layer(k, lattice.num_points, needed);
    indices.clear();
    for (std::size_t s = 0; s < needed.size(); ++s)
      if (needed[s]) indices.push_back(static_cast<int>(s));
    evaluate_density(lattice, k, indices, options.batch_size, density, sigma);
    stats.density_evaluations += static_cast<std::int64_t>(indices.size());
    std::fill(values.begin(), values.end(), 0.0f);
    for (std::size_t s = 0; s < indices.size(); ++s) {
      const int index = indices[s];
      if (std::isnan(sigma[s])) {
        const Eigen::Vector3f p = lattice.point(index % lattice.num_points.x(), index / lattice.num_points.x(), k);
        throw_input_error(options.source, "density at " + format_point(p), "is NaN (a diverged or corrupt model?)");
      }
      values[static_cast<std::size_t>(index)] = sigma[s];
    }
    for (const float v : values) (v > iso ? any_above : any_below) = true;
    progress("density", static_cast<double>(k + 1) / nz);
  });
  stats.marching_cubes_faces = mesh.num_triangles();

  if (mesh.empty() && options.allow_empty) {
    if (stats_out) *stats_out = stats;
    return mesh;
  }
  if (mesh.empty()) {
    const std::string where = " in the box " + format_box(box_min, box_max);
    const std::string threshold = format_number(static_cast<double>(iso));
    if (!any_above)
      throw_input_error(options.source, "nothing above density threshold " + threshold + where,
                        "the field is empty there (lower --threshold?)");
    ADF_CHECK(!any_below, "extract_mesh: samples on both sides of the threshold but no surface");
    throw_input_error(options.source, "everything" + where + " is above density threshold " + threshold,
                      "there is no surface (raise --threshold?)");
  }

  progress("cleanup", 0.0);
  CleanupStats cleanup_stats;
  mesh = cleanup_mesh(mesh, CleanupOptions{options.min_component_fraction, options.keep_largest, true}, &cleanup_stats);
  stats.degenerate_faces_removed = cleanup_stats.degenerate_faces_removed;
  stats.components_removed = cleanup_stats.components_removed;
  stats.faces_removed_with_components = cleanup_stats.faces_removed_with_components;
  progress("cleanup", 1.0);

  if (options.target_faces > 0) {
    progress("decimate", 0.0);
    mesh = decimate_mesh(mesh, DecimateOptions{options.target_faces, options.max_normal_deviation_deg});
    progress("decimate", 1.0);
  }
  if (callbacks.vertex_color) {
    progress("color", 0.0);
    add_colors(mesh, callbacks.vertex_color, options.batch_size);
    progress("color", 1.0);
  }
  stats.final_faces = mesh.num_triangles();
  if (stats_out) *stats_out = stats;
  return mesh;
}

}  // namespace adf
