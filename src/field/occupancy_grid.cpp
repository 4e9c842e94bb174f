#include "adf/field/occupancy_grid.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <utility>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::field {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from 24 bits.
float unit_float(std::uint64_t bits) { return static_cast<float>(bits >> 40) * 0x1.0p-24f; }

// out[i] = min(out[i], max(k, in[i])) for i in [0, n): one offset k of a 1D min-max transform
// (separate arrays, so the loop vectorises).
void relax_by_offset(std::uint8_t* __restrict out, const std::uint8_t* __restrict in, std::uint8_t k, int n) {
  for (int i = 0; i < n; ++i) out[i] = std::min(out[i], std::max(k, in[i]));
}

}  // namespace

void OccupancyGridOptions::check() const {
  const std::string what = "occupancy grid options";
  if (resolution < 2 || resolution > 1024 || resolution % 2 != 0)
    throw_input_error(what, "resolution", "expected an even number in [2, 1024], got " +
                                              std::to_string(resolution));
  if (!(decay > 0.0f && decay <= 1.0f))
    throw_input_error(what, "decay", "expected a value in (0, 1], got " + std::to_string(decay));
  if (!(density_threshold > 0.0f && std::isfinite(density_threshold)))
    throw_input_error(what, "density_threshold", "expected > 0, got " + std::to_string(density_threshold));
  if (!(mean_fraction >= 0.0f && std::isfinite(mean_fraction)))
    throw_input_error(what, "mean_fraction", "expected >= 0, got " + std::to_string(mean_fraction));
  if (warmup_updates < 0)
    throw_input_error(what, "warmup_updates", "expected >= 0, got " + std::to_string(warmup_updates));
  if (!(random_cell_fraction >= 0.0f && random_cell_fraction <= 1.0f))
    throw_input_error(what, "random_cell_fraction",
                      "expected a value in [0, 1], got " + std::to_string(random_cell_fraction));
  if (batch_size < 1)
    throw_input_error(what, "batch_size", "expected >= 1, got " + std::to_string(batch_size));
  spacing.check();
}

OccupancyGrid::OccupancyGrid(const OccupancyGridOptions& options)
    : options_(options), resolution_(options.resolution) {
  options_.check();
  const std::int64_t n = std::int64_t{resolution_} * resolution_ * resolution_;
  values_.assign(static_cast<std::size_t>(n), 0.0f);
  rebuild_bits();
}

OccupancyGrid::OccupancyGrid(const OccupancyGridOptions& options, std::vector<float> values,
                             std::uint64_t update_count, float threshold, const std::string& source)
    : options_(options), resolution_(options.resolution) {
  options_.check();
  load_with_threshold(std::move(values), update_count, threshold, source);
}

std::int64_t OccupancyGrid::occupied_count() const {
  std::int64_t count = 0;
  for (const std::uint64_t word : bits_) count += std::popcount(word);
  return count;
}

void OccupancyGrid::update(const DensityFn& density) {
  const std::int64_t n = n_cells();
  const std::uint64_t update_key = splitmix64(options_.seed ^ splitmix64(update_count_ + 1));

  // Cells to evaluate: all of them during warmup, else occupied + a random fraction.
  selected_.clear();
  const bool all = update_count_ < static_cast<std::uint64_t>(options_.warmup_updates);
  for (std::int64_t c = 0; c < n; ++c) {
    if (all || occupied(c) ||
        unit_float(splitmix64(update_key ^ (static_cast<std::uint64_t>(c) * 3))) <
            options_.random_cell_fraction)
      selected_.push_back(c);
  }
  fresh_.resize(selected_.size());

  const std::int64_t n_selected = static_cast<std::int64_t>(selected_.size());
  const std::int64_t batch = options_.batch_size;
  const std::int64_t n_batches = (n_selected + batch - 1) / batch;
  const float h = cell_size_contracted();
  const int res = resolution_;
  parallel_for(0, n_batches, 1, [&](std::int64_t b) {
    const std::int64_t begin = b * batch;
    const std::int64_t count = std::min(batch, n_selected - begin);
    std::vector<float> positions(static_cast<std::size_t>(3 * count));
    std::vector<float> sigma(static_cast<std::size_t>(count));
    std::vector<float> step(static_cast<std::size_t>(count));
    for (std::int64_t i = 0; i < count; ++i) {
      const std::int64_t c = selected_[static_cast<std::size_t>(begin + i)];
      const int iz = static_cast<int>(c % res);
      const int iy = static_cast<int>((c / res) % res);
      const int ix = static_cast<int>(c / (std::int64_t{res} * res));
      const std::uint64_t key = splitmix64(update_key ^ (static_cast<std::uint64_t>(c) * 3 + 1));
      const std::uint64_t key2 = splitmix64(key);
      const Eigen::Vector3f jitter(unit_float(key), unit_float(key << 24), unit_float(key2));
      const Eigen::Vector3f u =
          (Eigen::Vector3f(static_cast<float>(ix), static_cast<float>(iy), static_cast<float>(iz)) +
           jitter) * h - Eigen::Vector3f::Constant(kContractedHalfExtent);
      const Eigen::Vector3f x = uncontract(u);
      positions[static_cast<std::size_t>(3 * i + 0)] = x.x();
      positions[static_cast<std::size_t>(3 * i + 1)] = x.y();
      positions[static_cast<std::size_t>(3 * i + 2)] = x.z();
      step[static_cast<std::size_t>(i)] = options_.spacing.reference_step(inf_norm(x));
    }
    density(positions.data(), static_cast<int>(count), sigma.data());
    for (std::int64_t i = 0; i < count; ++i) {
      const float s = sigma[static_cast<std::size_t>(i)];
      fresh_[static_cast<std::size_t>(begin + i)] =
          std::isfinite(s) ? std::max(s, 0.0f) * step[static_cast<std::size_t>(i)] : 0.0f;
    }
  });

  for (float& v : values_) v *= options_.decay;
  for (std::int64_t i = 0; i < n_selected; ++i) {
    float& v = values_[static_cast<std::size_t>(selected_[static_cast<std::size_t>(i)])];
    v = std::max(v, fresh_[static_cast<std::size_t>(i)]);
  }
  ++update_count_;
  rebuild_bits();
}

void OccupancyGrid::rebuild_bits() {
  if (update_count_ == 0) {  // never updated: everything may hold matter
    const std::int64_t n = n_cells();
    bits_.assign(static_cast<std::size_t>((n + 63) / 64), ~std::uint64_t{0});
    if (n % 64 != 0) bits_.back() = (std::uint64_t{1} << (n % 64)) - 1;
    mean_ = 0.0f;
    threshold_ = 0.0f;
    rebuild_block_bits();
    return;
  }
  mean_ = saturated_mean();
  set_bits_above(std::min(options_.mean_fraction * mean_, options_.density_threshold));
}

float OccupancyGrid::saturated_mean() const {
  // Optical thickness saturates at 1 (an opaque step) for the mean: background cells are marched
  // with steps up to ~1e3 times longer, and their raw tau would swamp it.
  double sum = 0.0;
  for (const float v : values_) sum += static_cast<double>(std::min(v, 1.0f));
  return static_cast<float>(sum / static_cast<double>(n_cells()));
}

void OccupancyGrid::set_bits_above(float threshold) {
  threshold_ = threshold;
  const std::int64_t n = n_cells();
  bits_.assign(static_cast<std::size_t>((n + 63) / 64), 0);
  parallel_for(0, static_cast<std::int64_t>(bits_.size()), 1024, [&](std::int64_t w) {
    const std::int64_t first = 64 * w, count = std::min<std::int64_t>(64, n - first);
    std::uint64_t word = 0;
    for (std::int64_t b = 0; b < count; ++b)
      word |= static_cast<std::uint64_t>(values_[static_cast<std::size_t>(first + b)] > threshold_) << b;
    bits_[static_cast<std::size_t>(w)] = word;
  });
  rebuild_block_bits();
}

void OccupancyGrid::rebuild_block_bits() {
  blocks_ = (resolution_ + kBlock - 1) / kBlock;
  const std::int64_t n_blocks = std::int64_t{blocks_} * blocks_ * blocks_;
  block_bits_.assign(static_cast<std::size_t>((n_blocks + 63) / 64), 0);
  // Per row of cells (ix, iy): its z-runs of kBlock cells, a bit range of at most two words each.
  const auto any_bit = [&](std::int64_t first, std::int64_t count) {
    while (count > 0) {
      const auto w = static_cast<std::size_t>(first >> 6);
      const int shift = static_cast<int>(first & 63);
      const int take = static_cast<int>(std::min<std::int64_t>(count, 64 - shift));
      const std::uint64_t mask = take == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << take) - 1) << shift;
      if (bits_[w] & mask) return true;
      first += take, count -= take;
    }
    return false;
  };
  for (int ix = 0; ix < resolution_; ++ix)
    for (int iy = 0; iy < resolution_; ++iy) {
      const std::int64_t row = cell_index(ix, iy, 0);
      for (int bz = 0; bz < blocks_; ++bz) {
        const int z0 = bz * kBlock;
        if (!any_bit(row + z0, std::min(kBlock, resolution_ - z0))) continue;
        const std::int64_t b = (std::int64_t{ix / kBlock} * blocks_ + iy / kBlock) * blocks_ + bz;
        block_bits_[static_cast<std::size_t>(b >> 6)] |= std::uint64_t{1} << (b & 63);
      }
    }
  rebuild_block_distance();
}

void OccupancyGrid::rebuild_block_distance() {
  // Exact capped Chebyshev distance transform, separable: with f = 0 at occupied blocks and the
  // cap C elsewhere, d = min over blocks o of max_a |b_a - o_a| is three 1D min-max transforms
  // g(i) = min_j max(|i - j|, f(j)), one an axis (z, then y, then x). Capping f at C caps the
  // result at C exactly (max(|i - j|, min(f, C)) only adds the candidate C, which j = i gives),
  // and offsets |i - j| >= C cannot bring a value below C: C - 1 offsets a side.
  //  - z: f is binary, so g is the distance to the nearest occupied block of the row, two sweeps.
  //  - y, x: one vectorised pass over a whole slab (y) or the whole grid (x) an offset, reading
  //    the other buffer shifted by whole rows (slabs), which never crosses into the next slab.
  // Each pass is parallel over disjoint output ranges; the two buffers alternate.
  constexpr std::uint8_t kCap = kMaxBlockDistance;
  const std::int64_t nb = blocks_, row_len = nb, slab_len = nb * nb, n = nb * nb * nb;
  std::vector<std::uint8_t>& d = block_distance_;
  std::vector<std::uint8_t>& tmp = distance_scratch_;
  d.resize(static_cast<std::size_t>(n));
  tmp.resize(static_cast<std::size_t>(n));
  const std::int64_t max_offset = std::min<std::int64_t>(kCap - 1, nb - 1);
  const std::int64_t slab_grain = std::max<std::int64_t>(1, 32768 / slab_len);

  parallel_for(0, nb, slab_grain, [&](std::int64_t bx) {  // z: block bits -> d
    for (std::int64_t by = 0; by < nb; ++by) {
      const std::int64_t first = bx * slab_len + by * row_len;
      std::uint8_t* out = d.data() + first;
      const auto occupied_block = [&](std::int64_t bz) {
        const std::int64_t b = first + bz;
        return (block_bits_[static_cast<std::size_t>(b >> 6)] >> (b & 63)) & 1u;
      };
      std::uint8_t run = kCap;
      for (std::int64_t bz = 0; bz < nb; ++bz)
        out[bz] = run = occupied_block(bz) ? 0 : static_cast<std::uint8_t>(std::min<int>(run + 1, kCap));
      run = kCap;
      for (std::int64_t bz = nb - 1; bz >= 0; --bz) {
        run = occupied_block(bz) ? 0 : static_cast<std::uint8_t>(std::min<int>(run + 1, kCap));
        out[bz] = std::min(out[bz], run);
      }
    }
  });
  parallel_for(0, nb, slab_grain, [&](std::int64_t bx) {  // y: d -> tmp
    const std::uint8_t* in = d.data() + bx * slab_len;
    std::uint8_t* out = tmp.data() + bx * slab_len;
    std::copy_n(in, slab_len, out);
    for (std::int64_t k = 1; k <= max_offset; ++k) {
      const auto k8 = static_cast<std::uint8_t>(k);
      const auto len = static_cast<int>(slab_len - k * row_len);
      relax_by_offset(out + k * row_len, in, k8, len);  // row by from row by - k
      relax_by_offset(out, in + k * row_len, k8, len);  // row by from row by + k
    }
  });
  parallel_for_ranges(0, n, 32768, [&](std::int64_t begin, std::int64_t end) {  // x: tmp -> d
    std::copy(tmp.begin() + begin, tmp.begin() + end, d.begin() + begin);
    for (std::int64_t k = 1; k <= max_offset; ++k) {
      const auto k8 = static_cast<std::uint8_t>(k);
      const std::int64_t shift = k * slab_len;
      const std::int64_t lo = std::max(begin, shift), hi = std::min(end, n - shift);
      if (end > lo) relax_by_offset(d.data() + lo, tmp.data() + lo - shift, k8, static_cast<int>(end - lo));
      if (hi > begin) relax_by_offset(d.data() + begin, tmp.data() + begin + shift, k8, static_cast<int>(hi - begin));
    }
  });
}

void OccupancyGrid::check_values(const std::vector<float>& values, const std::string& source) const {
  const auto cells = static_cast<std::size_t>(resolution_) * static_cast<std::size_t>(resolution_) *
                     static_cast<std::size_t>(resolution_);
  if (values.size() != cells)
    throw_input_error(source, "occupancy_grid.values",
                      "expected " + std::to_string(cells) + " values (resolution " +
                          std::to_string(resolution_) + "^3), got " + std::to_string(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!(values[i] >= 0.0f && std::isfinite(values[i])))
      throw_input_error(source, "occupancy_grid.values[" + std::to_string(i) + "]",
                        "expected a finite value >= 0, got " + std::to_string(values[i]));
}

void OccupancyGrid::load(const std::vector<float>& values, std::uint64_t update_count,
                         const std::string& source) {
  check_values(values, source);
  values_ = values;
  update_count_ = update_count;
  rebuild_bits();
}

void OccupancyGrid::load_with_threshold(std::vector<float> values, std::uint64_t update_count, float threshold,
                                        const std::string& source) {
  check_values(values, source);
  if (!(threshold >= 0.0f && std::isfinite(threshold)))
    throw_input_error(source, "threshold", "expected a finite value >= 0, got " + std::to_string(threshold));
  values_ = std::move(values);
  update_count_ = update_count;
  mean_ = saturated_mean();
  set_bits_above(threshold);
}

}  // namespace adf::field
