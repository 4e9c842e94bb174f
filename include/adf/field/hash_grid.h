#pragma once
// Multi-resolution hash encoding (Instant-NGP, Mueller et al. 2022), block kernels.
//
// Level l has resolution N_l; a position x in [0,1]^3 maps to grid coordinates x * N_l, whose
// cell's 8 lattice corners (integer coordinates in [0, N_l]) are looked up and trilinearly
// interpolated. Coordinates are clamped to the cell range, so x == 1 lands on the last cell.
// Dense levels ((N_l+1)^3 <= T) index x + y (N_l+1) + z (N_l+1)^2; hashed levels use
// x + ((y * 2654435761) ^ (z * 805459861)) mod T (GridHash::AddX) or Instant-NGP's
// (x * 1) ^ (y * 2654435761) ^ (z * 805459861) mod T (GridHash::Xor), in uint32 arithmetic.
#include <cstdint>

#include "adf/field/field_config.h"

namespace adf::field {

// Gradient chunks: the grid gradient is tracked in chunks of 2^kGradChunkLog2 floats so that
// clearing, reducing and the Adam step touch only chunks some sample wrote to.
inline constexpr int kGradChunkLog2 = 6;

// The 8 corners of the cell containing one position at one level.
struct CellCorners {
  std::uint32_t index[8];  // entry index within the level
  float weight[8];         // trilinear weight; corner c has offset bits (c&1, c>>1&1, c>>2&1)
};

// Grid coordinate of x in [0,1] at resolution n, split into cell and fraction. Shared by the
// fast kernels and the scalar reference so both pick the same cell.
inline void grid_cell(float x, std::uint32_t n, std::uint32_t& cell, float& frac) {
  const float p = x * static_cast<float>(n);
  float c = p >= 0.0f ? static_cast<float>(static_cast<std::int32_t>(p)) : 0.0f;
  const float last = static_cast<float>(n - 1);
  if (c > last) c = last;
  cell = static_cast<std::uint32_t>(c);
  frac = p - c;
  if (frac < 0.0f) frac = 0.0f;
  if (frac > 1.0f) frac = 1.0f;
}

// The (y, z) part both hashes share: (y * 2654435761) ^ (z * 805459861), uint32 arithmetic.
inline std::uint32_t hash_yz(std::uint32_t y, std::uint32_t z) { return (y * 2654435761u) ^ (z * 805459861u); }

inline std::uint32_t grid_index(const GridLevel& level, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  if (level.dense) {
    const std::uint32_t side = level.resolution + 1;
    return x + side * (y + side * z);
  }
  const std::uint32_t yz = hash_yz(y, z);
  return (level.hash_add_x ? x + yz : x ^ yz) & (level.n_entries - 1);
}

inline CellCorners cell_corners(const GridLevel& level, float x, float y, float z) {
  std::uint32_t c[3];
  float f[3];
  grid_cell(x, level.resolution, c[0], f[0]);
  grid_cell(y, level.resolution, c[1], f[1]);
  grid_cell(z, level.resolution, c[2], f[2]);
  CellCorners out;
  for (int k = 0; k < 8; ++k) {
    const std::uint32_t bx = k & 1, by = (k >> 1) & 1, bz = (k >> 2) & 1;
    out.index[k] = grid_index(level, c[0] + bx, c[1] + by, c[2] + bz);
    out.weight[k] = (bx ? f[0] : 1.0f - f[0]) * (by ? f[1] : 1.0f - f[1]) * (bz ? f[2] : 1.0f - f[2]);
  }
  return out;
}

// enc[(l*F + f) * kBlockSize + s] = interpolated feature f of level l for sample s, for all
// kBlockSize samples of the block. pos is SoA: pos[axis * kBlockSize + s], values in [0,1].
void hash_grid_encode_block(const FieldConfig& config, const ParamLayout& layout, const float* params,
                            const float* pos, float* enc);

// fp16 inference tables (F = 2 only). Each entry's two features are rounded to IEEE binary16
// (round to nearest even) and packed in one uint32: feature 0 in the low 16 bits, feature 1 in
// the high. Levels are contiguous as in the parameter vector, so level l starts at entry
// layout.levels[l].offset / 2 and the table has layout.n_grid_params / 2 entries.
inline constexpr int kHalfGridFeatures = 2;

// binary16 <-> binary32. F16C instructions when the build has them, else the plain bit
// conversions below (which give the same results: tested exhaustively).
std::uint16_t half_from_float(float x);
float float_from_half(std::uint16_t h);
std::uint16_t half_from_float_bits(float x);    // round to nearest even; overflow to +-inf
float float_from_half_bits(std::uint16_t h);    // exact (every binary16 is a binary32)

// Packs the grid part of params (layout.n_grid_params floats) into table
// (layout.n_grid_params / 2 entries; allocate kHalfTablePadding more, which the encoder may read
// past the last level and ignores). Requires config.n_features_per_level == 2.
inline constexpr int kHalfTablePadding = 1;
void hash_grid_pack_half(const ParamLayout& layout, const float* params, std::uint32_t* table);

// hash_grid_encode_block on the packed fp16 table: the same cells, fractions and weights as the
// fp32 kernel (same clamps, so the same cell for every position), entries widened to float
// before the trilinear sum. AVX-512 gathers when __AVX512F__, a scalar loop otherwise.
// Requires config.n_features_per_level == 2.
void hash_grid_encode_block_half(const FieldConfig& config, const ParamLayout& layout, const std::uint32_t* table,
                                 const float* pos, float* enc);

// Scatters d_enc (same layout as enc) times the trilinear weights into grid_grad (indexed like
// the parameter vector) for the first n_valid samples, and marks the chunks written in
// chunk_touched (one byte per 2^kGradChunkLog2 floats).
void hash_grid_backward_block(const FieldConfig& config, const ParamLayout& layout, const float* pos,
                              int n_valid, const float* d_enc, float* grid_grad,
                              std::uint8_t* chunk_touched);

}  // namespace adf::field
