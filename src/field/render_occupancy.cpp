#include "adf/field/render_occupancy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::field {
namespace {

// Index of a point of the fine lattice restricted to the box: n points a side.
struct BoxLattice {
  int first;  // fine index of the box's low face
  int n;      // points a side
  std::size_t at(int i, int j, int k) const {
    return (static_cast<std::size_t>(i - first) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j - first)) *
               static_cast<std::size_t>(n) +
           static_cast<std::size_t>(k - first);
  }
};

// sigma * reference_step at working-frame positions (xyz interleaved), in parallel batches.
std::vector<float> optical_thickness(const std::vector<float>& positions, const DensityFn& density,
                                     const OccupancyGridOptions& options) {
  const auto n = static_cast<std::int64_t>(positions.size() / 3);
  std::vector<float> tau(static_cast<std::size_t>(n));
  const std::int64_t batch = options.batch_size;
  parallel_for(0, (n + batch - 1) / batch, 1, [&](std::int64_t b) {
    const std::int64_t begin = b * batch;
    const auto count = static_cast<int>(std::min(batch, n - begin));
    float* out = tau.data() + begin;
    density(positions.data() + 3 * begin, count, out);
    for (int i = 0; i < count; ++i) {
      const float* x = positions.data() + 3 * (begin + i);
      const float m = inf_norm(Eigen::Vector3f(x[0], x[1], x[2]));
      out[i] = std::isfinite(out[i]) ? std::max(out[i], 0.0f) * options.spacing.reference_step(m) : 0.0f;
    }
  });
  return tau;
}

}  // namespace

void check_occupancy_refine(int factor, const std::string& source) {
  if (factor != 1 && factor != 2 && factor != 4)
    throw_input_error(source, "occupancy_refine", "expected 1, 2 or 4, got " + std::to_string(factor));
}

OccupancyGrid refine_occupancy_grid(const OccupancyGrid& grid, const DensityFn& density_work, int factor) {
  check_occupancy_refine(factor, "render occupancy");
  OccupancyGridOptions options = grid.options();
  options.resolution = grid.resolution() * factor;
  if (options.resolution > 1024)
    throw_input_error("render occupancy", "occupancy_refine",
                      "the refined grid would have " + std::to_string(options.resolution) + " cells a side (at most 1024)");
  if (factor == 1 || grid.update_count() == 0) return grid;
  const int res = options.resolution;
  // The identity box [-1,1]^3 is the middle half of the contracted cube: cells [res/4, 3res/4).
  const int box_lo = res / 4, box_hi = 3 * res / 4;
  const float h = 2.0f * kContractedHalfExtent / static_cast<float>(res);  // cell side
  const auto parent_occupied = [&](int i, int j, int k) {
    return grid.occupied(Eigen::Vector3i(i / factor, j / factor, k / factor));
  };
  const auto in_box = [&](int i, int j, int k) {
    return i >= box_lo && i < box_hi && j >= box_lo && j < box_hi && k >= box_lo && k < box_hi;
  };

  // Points to evaluate: the corners and centres of the fine box cells whose parent is occupied
  // (centres in (i, j, k) order; centre_first[i - box_lo]: the first centre of slab i).
  const BoxLattice lattice{box_lo, box_hi - box_lo + 1};
  std::vector<std::uint8_t> corner_needed(static_cast<std::size_t>(lattice.n) * lattice.n * lattice.n, 0);
  std::vector<float> centre_positions;
  std::vector<std::size_t> centre_first;
  for (int i = box_lo; i < box_hi; ++i) {
    centre_first.push_back(centre_positions.size() / 3);
    for (int j = box_lo; j < box_hi; ++j)
      for (int k = box_lo; k < box_hi; ++k) {
        if (!parent_occupied(i, j, k)) continue;
        for (int c = 0; c < 8; ++c) corner_needed[lattice.at(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2))] = 1;
        for (const int a : {i, j, k})
          centre_positions.push_back((static_cast<float>(a) + 0.5f) * h - kContractedHalfExtent);
      }
  }
  std::vector<float> corner_positions;
  std::vector<std::size_t> corner_index;
  for (int i = box_lo; i <= box_hi; ++i)
    for (int j = box_lo; j <= box_hi; ++j)
      for (int k = box_lo; k <= box_hi; ++k) {
        const std::size_t q = lattice.at(i, j, k);
        if (!corner_needed[q]) continue;
        corner_index.push_back(q);
        for (const int a : {i, j, k}) corner_positions.push_back(static_cast<float>(a) * h - kContractedHalfExtent);
      }
  const std::vector<float> corner_tau_list = optical_thickness(corner_positions, density_work, options);
  const std::vector<float> centre_tau = optical_thickness(centre_positions, density_work, options);
  std::vector<float> corner_tau(corner_needed.size(), 0.0f);
  for (std::size_t p = 0; p < corner_index.size(); ++p) corner_tau[corner_index[p]] = corner_tau_list[p];

  // Fine values: the largest of the 9 points in the box (0 under an empty parent), the parent's
  // value beyond it; the bitfield then uses the trained grid's threshold. Slabs in parallel.
  std::vector<float> values(static_cast<std::size_t>(res) * res * res);
  parallel_for(0, res, 1, [&](std::int64_t slab) {
    const auto i = static_cast<int>(slab);
    std::size_t centre = i >= box_lo && i < box_hi ? centre_first[static_cast<std::size_t>(i - box_lo)] : 0;
    for (int j = 0; j < res; ++j)
      for (int k = 0; k < res; ++k) {
        float& v = values[static_cast<std::size_t>((static_cast<std::int64_t>(i) * res + j) * res + k)];
        if (!in_box(i, j, k)) {
          v = grid.values()[static_cast<std::size_t>(grid.cell_index(i / factor, j / factor, k / factor))];
          continue;
        }
        v = 0.0f;
        if (!parent_occupied(i, j, k)) continue;
        v = centre_tau[centre++];
        for (int c = 0; c < 8; ++c)
          v = std::max(v, corner_tau[lattice.at(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2))]);
      }
  });
  return OccupancyGrid(options, std::move(values), grid.update_count(), grid.threshold(), "refined occupancy grid");
}

}  // namespace adf::field
