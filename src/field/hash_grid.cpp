#include "adf/field/hash_grid.h"

#include <algorithm>
#include <cstddef>

namespace adf::field {
namespace {

// Per level, the kernels run in two passes over the block: pass 1 computes the 8 corner
// offsets and weights of every sample (a branch-free loop the compiler vectorises) and issues
// a prefetch for each corner; pass 2 then gathers or scatters. The tables of the fine levels
// are megabytes of random access, so overlapping the 1024 cache misses of a block, instead of
// waiting for each sample's 8, is what makes the encoding fast.
struct BlockCorners {
  alignas(64) std::uint32_t at[8][kBlockSize];  // float offset of the entry within the level
  alignas(64) float weight[8][kBlockSize];
};

inline void prefetch_read(const void* p) { __builtin_prefetch(p, 0, 3); }
inline void prefetch_write(const void* p) { __builtin_prefetch(p, 1, 3); }

template <int F, bool kWrite>
void block_corners(const GridLevel& level, const float* pos, const float* table, BlockCorners& bc) {
  const auto n = static_cast<float>(level.resolution);
  const auto last = static_cast<float>(level.resolution - 1);
  // Per axis: cell and fraction (same arithmetic as grid_cell() in hash_grid.h, branch-free).
  alignas(64) std::uint32_t cell[3][kBlockSize];
  alignas(64) float frac[3][2][kBlockSize];  // [axis][0: 1 - f, 1: f]
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < kBlockSize; ++s) {
      const float p = pos[a * kBlockSize + s] * n;
      const float cf = std::min(std::max(static_cast<float>(static_cast<std::int32_t>(p)), 0.0f), last);
      const float f = std::min(std::max(p - cf, 0.0f), 1.0f);
      cell[a][s] = static_cast<std::uint32_t>(static_cast<std::int32_t>(cf));
      frac[a][0][s] = 1.0f - f;
      frac[a][1][s] = f;
    }
  // Per corner: one simple loop over samples each, which the compiler vectorises.
  const std::uint32_t side = level.resolution + 1;
  const std::uint32_t mask = level.n_entries - 1;
  for (int k = 0; k < 8; ++k) {
    const std::uint32_t bx = k & 1, by = (k >> 1) & 1, bz = (k >> 2) & 1;
    std::uint32_t* at = bc.at[k];
    if (level.dense) {
      for (int s = 0; s < kBlockSize; ++s)
        at[s] = ((cell[0][s] + bx) + side * ((cell[1][s] + by) + side * (cell[2][s] + bz))) * F;
    } else {
      for (int s = 0; s < kBlockSize; ++s)
        at[s] = (((cell[0][s] + bx) ^ ((cell[1][s] + by) * 2654435761u) ^ ((cell[2][s] + bz) * 805459861u)) & mask) * F;
    }
    float* w = bc.weight[k];
    const float* fx = frac[0][bx];
    const float* fy = frac[1][by];
    const float* fz = frac[2][bz];
    for (int s = 0; s < kBlockSize; ++s) w[s] = fx[s] * fy[s] * fz[s];
  }
  for (int k = 0; k < 8; ++k)
    for (int s = 0; s < kBlockSize; ++s) {
      if constexpr (kWrite)
        prefetch_write(table + bc.at[k][s]);
      else
        prefetch_read(table + bc.at[k][s]);
    }
}

// Both kernels are software-pipelined over levels: the corners of level l+1 are computed and
// prefetched before level l is gathered (or scattered), so its misses overlap useful work.
template <int F>
void encode_all(const FieldConfig& config, const ParamLayout& layout, const float* params, const float* pos,
                float* enc) {
  BlockCorners corners[2];
  const auto level_at = [&](int l) -> const GridLevel& { return layout.levels[static_cast<std::size_t>(l)]; };
  block_corners<F, false>(level_at(0), pos, params + level_at(0).offset, corners[0]);
  for (int l = 0; l < config.n_levels; ++l) {
    if (l + 1 < config.n_levels)
      block_corners<F, false>(level_at(l + 1), pos, params + level_at(l + 1).offset, corners[(l + 1) & 1]);
    const BlockCorners& bc = corners[l & 1];
    const float* table = params + level_at(l).offset;
    float* out = enc + static_cast<std::size_t>(l) * F * kBlockSize;
    for (int s = 0; s < kBlockSize; ++s) {
      float acc[F] = {};
      for (int k = 0; k < 8; ++k) {
        const float* entry = table + bc.at[k][s];
        const float w = bc.weight[k][s];
        for (int f = 0; f < F; ++f) acc[f] += w * entry[f];
      }
      for (int f = 0; f < F; ++f) out[f * kBlockSize + s] = acc[f];
    }
  }
}

template <int F>
void backward_all(const FieldConfig& config, const ParamLayout& layout, const float* pos, int n_valid,
                  const float* d_enc, float* grad, std::uint8_t* chunk_touched) {
  BlockCorners corners[2];
  const auto level_at = [&](int l) -> const GridLevel& { return layout.levels[static_cast<std::size_t>(l)]; };
  block_corners<F, true>(level_at(0), pos, grad + level_at(0).offset, corners[0]);
  for (int l = 0; l < config.n_levels; ++l) {
    if (l + 1 < config.n_levels)
      block_corners<F, true>(level_at(l + 1), pos, grad + level_at(l + 1).offset, corners[(l + 1) & 1]);
    const BlockCorners& bc = corners[l & 1];
    const GridLevel& level = level_at(l);
    const float* d = d_enc + static_cast<std::size_t>(l) * F * kBlockSize;
    for (int s = 0; s < n_valid; ++s) {
      float ds[F];
      for (int f = 0; f < F; ++f) ds[f] = d[f * kBlockSize + s];
      for (int k = 0; k < 8; ++k) {
        const std::int64_t at = level.offset + bc.at[k][s];
        const float w = bc.weight[k][s];
        for (int f = 0; f < F; ++f) grad[at + f] += w * ds[f];
        chunk_touched[at >> kGradChunkLog2] = 1;  // an entry never straddles a chunk: F divides 64
      }
    }
  }
}

}  // namespace

void hash_grid_encode_block(const FieldConfig& config, const ParamLayout& layout, const float* params,
                            const float* pos, float* enc) {
  switch (config.n_features_per_level) {
    case 1: return encode_all<1>(config, layout, params, pos, enc);
    case 2: return encode_all<2>(config, layout, params, pos, enc);
    case 4: return encode_all<4>(config, layout, params, pos, enc);
    default: return encode_all<8>(config, layout, params, pos, enc);
  }
}

void hash_grid_backward_block(const FieldConfig& config, const ParamLayout& layout, const float* pos,
                              int n_valid, const float* d_enc, float* grid_grad,
                              std::uint8_t* chunk_touched) {
  switch (config.n_features_per_level) {
    case 1: return backward_all<1>(config, layout, pos, n_valid, d_enc, grid_grad, chunk_touched);
    case 2: return backward_all<2>(config, layout, pos, n_valid, d_enc, grid_grad, chunk_touched);
    case 4: return backward_all<4>(config, layout, pos, n_valid, d_enc, grid_grad, chunk_touched);
    default: return backward_all<8>(config, layout, pos, n_valid, d_enc, grid_grad, chunk_touched);
  }
}

}  // namespace adf::field
