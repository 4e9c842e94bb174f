#pragma once
// Occupancy grid over the contracted cube [-2,2]^3 (contraction.h), instant-ngp style:
// a float grid of optical thicknesses updated by an exponential moving maximum, and the bitfield
// derived from it that the ray marcher reads. No cascades: the contracted cube already covers
// every distance (its cells grow like |x|_inf^2 in the working frame beyond the unit box).
//
// Stored value of a cell: the optical thickness tau = sigma(x) * spacing.reference_step(|x|_inf)
// of one march step at a jittered point x of the cell (sigma alone is not comparable across the
// grid: background cells are marched with steps up to ~1e3 times longer than the unit box).
//
// update(): values *= decay; every cell (the first warmup_updates updates) or the occupied
// cells plus a random random_cell_fraction of all cells (later) get a fresh density at a
// jittered point; value = max(decayed, fresh). Then threshold = min(mean_fraction * mean(min(values,
// 1)), density_threshold) and occupied = value > threshold. A fresh grid has every cell occupied.
// Deterministic given options.seed: the jitter of (update, cell) comes from a counter hash.
#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "adf/field/contraction.h"
#include "adf/field/sample_spacing.h"

namespace adf::field {

// Evaluates sigma (1 / working-frame units) at n positions (xyz interleaved, working frame).
// Called concurrently from several threads with batches of up to batch_size: must be
// thread-safe.
using DensityFn = std::function<void(const float* positions_work, int n, float* sigma_out)>;

struct OccupancyGridOptions {
  int resolution = 128;              // cells per side of the contracted cube
  float decay = 0.95f;               // per update
  float density_threshold = 0.01f;   // upper bound of the threshold on tau (an opacity ~1%)
  float mean_fraction = 1.0f;        // threshold = min(mean_fraction * mean, density_threshold) (instant-ngp: the mean)
  int warmup_updates = 16;           // updates that re-evaluate every cell
  float random_cell_fraction = 0.25f;// afterwards: occupied cells + this fraction at random
  int batch_size = 4096;             // positions per DensityFn call
  std::uint64_t seed = 0x0cc0;
  SampleSpacing spacing;             // gives reference_step() for tau

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

class OccupancyGrid {
 public:
  explicit OccupancyGrid(const OccupancyGridOptions& options = {});
  // A grid derived from another (render_occupancy.h): these values (cell_index order, moved in,
  // never zero-filled first) and update count, bits = value > threshold. Throws like
  // load_with_threshold.
  OccupancyGrid(const OccupancyGridOptions& options, std::vector<float> values, std::uint64_t update_count,
                float threshold, const std::string& source);

  // One EMA update. Calls `density` with batches of options.batch_size positions from a
  // parallel loop.
  void update(const DensityFn& density);

  int resolution() const { return resolution_; }
  std::int64_t n_cells() const { return static_cast<std::int64_t>(values_.size()); }
  float cell_size_contracted() const { return 2.0f * kContractedHalfExtent / static_cast<float>(resolution_); }
  std::int64_t cell_index(int ix, int iy, int iz) const {
    return (static_cast<std::int64_t>(ix) * resolution_ + iy) * resolution_ + iz;
  }
  // Cell containing a contracted point (clamped into the grid). Inline: the ray marcher asks
  // once per step (perf: ~7% of a render as two out-of-line calls). Truncation equals floor
  // after the clamp at 0 for every finite input.
  Eigen::Vector3i cell_of_contracted(const Eigen::Vector3f& u) const {
    const float scale = static_cast<float>(resolution_) / (2.0f * kContractedHalfExtent);
    Eigen::Vector3i cell;
    for (int a = 0; a < 3; ++a)
      cell[a] = std::clamp(static_cast<int>((u[a] + kContractedHalfExtent) * scale), 0, resolution_ - 1);
    return cell;
  }
  Eigen::Vector3f cell_min_contracted(const Eigen::Vector3i& cell) const {
    return cell.cast<float>() * cell_size_contracted() - Eigen::Vector3f::Constant(kContractedHalfExtent);
  }

  bool occupied(std::int64_t cell) const {
    return (bits_[static_cast<std::size_t>(cell >> 6)] >> (cell & 63)) & 1u;
  }
  bool occupied(const Eigen::Vector3i& cell) const {
    return occupied(cell_index(cell.x(), cell.y(), cell.z()));
  }
  bool occupied_contracted(const Eigen::Vector3f& u) const { return occupied(cell_of_contracted(u)); }

  // Blocks of kBlock^3 cells (block b holds cells [kBlock * b, kBlock * b + kBlock) a side, cut
  // at the grid's edge): whether any cell of the block holding `cell` is occupied. The ray
  // marcher crosses an empty block in one step instead of kBlock or more cell steps.
  static constexpr int kBlock = 4;
  bool block_occupied(const Eigen::Vector3i& cell) const {
    const std::int64_t b =
        (static_cast<std::int64_t>(cell.x() / kBlock) * blocks_ + cell.y() / kBlock) * blocks_ + cell.z() / kBlock;
    return (block_bits_[static_cast<std::size_t>(b >> 6)] >> (b & 63)) & 1u;
  }
  // Chebyshev (L-inf) distance in blocks from a block to the nearest occupied block, capped at
  // kMaxBlockDistance (0: the block is occupied; the cap everywhere when no block is). Derived
  // from the block bits whenever they change (three 1D min-max passes: ~0.2 ms for 32^3 blocks,
  // ~1.6 ms for 64^3, on 2 cores).
  static constexpr int kMaxBlockDistance = 15;
  // r such that every block within Chebyshev distance r (in blocks) of the block holding `cell`
  // is empty: distance - 1, in [0, kMaxBlockDistance - 1] for an empty block, -1 for an occupied
  // one. The box of cells [kBlock * (b - r), kBlock * (b + r + 1)) a side (b: the block's index,
  // cut at the grid's edges) holds no occupied cell: the ray marcher crosses it in one step.
  int empty_block_radius(const Eigen::Vector3i& cell) const {
    const std::int64_t b =
        (static_cast<std::int64_t>(cell.x() / kBlock) * blocks_ + cell.y() / kBlock) * blocks_ + cell.z() / kBlock;
    return static_cast<int>(block_distance_[static_cast<std::size_t>(b)]) - 1;
  }
  bool occupied_work(const Eigen::Vector3f& x_work) const { return occupied_contracted(contract(x_work)); }

  std::int64_t occupied_count() const;
  float threshold() const { return threshold_; }
  float mean_value() const { return mean_; }
  std::uint64_t update_count() const { return update_count_; }
  const OccupancyGridOptions& options() const { return options_; }

  // Raw state for checkpoints: the values (cell_index order) and the update count. The
  // bitfield and threshold are rebuilt from them.
  const std::vector<float>& values() const { return values_; }
  const std::vector<std::uint64_t>& bits() const { return bits_; }
  // Throws adf::InputError (naming `source`) when values.size() != resolution^3 or a value is
  // negative or not finite.
  void load(const std::vector<float>& values, std::uint64_t update_count, const std::string& source);
  // The same with a given threshold instead of the one derived from the values (a grid derived
  // from another, render_occupancy.h); threshold >= 0.
  void load_with_threshold(std::vector<float> values, std::uint64_t update_count, float threshold,
                           const std::string& source);

 private:
  void check_values(const std::vector<float>& values, const std::string& source) const;
  void rebuild_bits();
  void set_bits_above(float threshold);
  void rebuild_block_bits();
  void rebuild_block_distance();
  float saturated_mean() const;

  OccupancyGridOptions options_;
  int resolution_;
  std::vector<float> values_;
  std::vector<std::uint64_t> bits_;
  int blocks_ = 0;                         // blocks a side: ceil(resolution / kBlock)
  std::vector<std::uint64_t> block_bits_;  // block_occupied, derived from bits_
  std::vector<std::uint8_t> block_distance_;  // per block (block index order), from block_bits_
  std::vector<std::uint8_t> distance_scratch_;  // the transform's intermediate pass
  std::vector<std::int64_t> selected_;  // scratch: cells evaluated by the current update
  std::vector<float> fresh_;            // scratch: their fresh tau
  float threshold_ = 0.0f;
  float mean_ = 0.0f;
  std::uint64_t update_count_ = 0;
};

}  // namespace adf::field
