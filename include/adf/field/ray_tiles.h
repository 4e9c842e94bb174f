#pragma once
// The tile loop of the wavefront renderers (field_renderer.cpp, the hybrid renderer): n rays in
// tiles of `tile` consecutive rays, tiles in parallel, each tile handed to
// fn(first_ray, ray_count, scratch) with a per-thread Scratch (allocated on a thread's first
// tile and kept: no allocation per tile). Scratch needs `int max_per_ray`, a per-ray `count`
// vector and `reserve(tile, max_samples_per_ray)`. Tiles write disjoint outputs, so results do
// not depend on the thread count.
#include <algorithm>
#include <cstdint>

#include "adf/core/parallel.h"

namespace adf::field {

template <typename Scratch, typename TileFn>
void for_each_ray_tile(std::int64_t n, int tile, int max_samples_per_ray, const TileFn& fn) {
  tile = std::max(1, tile);
  const std::int64_t n_tiles = (n + tile - 1) / tile;
  parallel_for(0, n_tiles, 1, [&](std::int64_t t) {
    thread_local Scratch scratch;
    if (scratch.max_per_ray != max_samples_per_ray || static_cast<int>(scratch.count.size()) < tile)
      scratch.reserve(tile, max_samples_per_ray);
    const std::int64_t first = t * tile;
    fn(first, static_cast<int>(std::min<std::int64_t>(tile, n - first)), scratch);
  });
}

}  // namespace adf::field
