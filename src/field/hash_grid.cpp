#include "adf/field/hash_grid.h"

#include <algorithm>
#include <bit>
#include <cstddef>

#if defined(__AVX512F__) || defined(__F16C__) || defined(__SSE2__)
#include <immintrin.h>
#endif

#include "adf/core/error.h"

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

template <int F, bool kWrite, typename Entry>
void block_corners(const GridLevel& level, const float* pos, const Entry* table, BlockCorners& bc) {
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
    } else if (level.hash_add_x) {
      for (int s = 0; s < kBlockSize; ++s)
        at[s] = (((cell[0][s] + bx) + hash_yz(cell[1][s] + by, cell[2][s] + bz)) & mask) * F;
    } else {
      for (int s = 0; s < kBlockSize; ++s)
        at[s] = (((cell[0][s] + bx) ^ hash_yz(cell[1][s] + by, cell[2][s] + bz)) & mask) * F;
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

// One level's scatter for F = 2 where the x + 1 corner's entry follows the x corner's (dense
// levels, GridHash::AddX): per (y, z) corner pair one 4-float read-modify-write of both
// entries, instead of four 1-float ones. The same float operations in the same order as the
// scalar loop (each element gets its samples', then its corners', products in turn: pairs are
// visited in corner order), so the gradients are bit-identical. An AddX x corner on the level's
// last entry wraps its x + 1 corner to entry 0: that pair is scattered as two corners.
#if defined(__SSE2__)
void scatter_level_pairs(const GridLevel& level, const BlockCorners& bc, const float* d, int n_valid, float* grad,
                         std::uint8_t* chunk_touched) {
  const std::uint32_t last_entry = (level.n_entries - 1) * 2;  // float offset of the level's last entry
  const bool may_wrap = !level.dense;
  for (int s = 0; s < n_valid; ++s) {
    const float d0 = d[s], d1 = d[kBlockSize + s];
    const __m128 ds = _mm_setr_ps(d0, d1, d0, d1);
    for (int k = 0; k < 8; k += 2) {
      const std::uint32_t a = bc.at[k][s];
      if (may_wrap && a == last_entry) {
        for (const int c : {k, k + 1}) {
          const std::int64_t at = level.offset + bc.at[c][s];
          const float w = bc.weight[c][s];
          grad[at] += w * d0;
          grad[at + 1] += w * d1;
          chunk_touched[at >> kGradChunkLog2] = 1;
        }
        continue;
      }
      const std::int64_t at = level.offset + a;
      const float w0 = bc.weight[k][s], w1 = bc.weight[k + 1][s];
      float* g = grad + at;
      _mm_storeu_ps(g, _mm_add_ps(_mm_loadu_ps(g), _mm_mul_ps(_mm_setr_ps(w0, w0, w1, w1), ds)));
      chunk_touched[at >> kGradChunkLog2] = 1;
      chunk_touched[(at + 2) >> kGradChunkLog2] = 1;  // the x + 1 entry may open the next chunk
    }
  }
}
#endif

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
#if defined(__SSE2__)
    if (F == 2 && (level.dense || level.hash_add_x)) {
      scatter_level_pairs(level, bc, d, n_valid, grad, chunk_touched);
      continue;
    }
#endif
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

// ---- fp16 tables -------------------------------------------------------------------------

inline float feature_lo(std::uint32_t entry) { return float_from_half(static_cast<std::uint16_t>(entry & 0xffffu)); }
inline float feature_hi(std::uint32_t entry) { return float_from_half(static_cast<std::uint16_t>(entry >> 16)); }

#if defined(__AVX512F__)

// GCC 12's unmasked forms of some intrinsics pass _mm512_undefined_*() and trip
// -Wuninitialized (see simd.h); their all-lanes masked forms below are the same instructions.
constexpr __mmask16 kAllLanes = 0xFFFF;

// Widens binary16 lanes: the low (kHigh = false) or high 16 bits of each 32-bit lane.
template <bool kHigh>
inline __m512 widen_half(__m512i v) {
  if constexpr (kHigh) v = _mm512_maskz_srli_epi32(kAllLanes, v, 16);
  return _mm512_maskz_cvtph_ps(kAllLanes, _mm512_maskz_cvtepi32_epi16(kAllLanes, v));
}

// One level's constants, broadcast to 16 lanes.
struct LevelLanes {
  __m512 n, last;
  __m512i side, mask;
  bool dense, hash_add_x;
  explicit LevelLanes(const GridLevel& level)
      : n(_mm512_set1_ps(static_cast<float>(level.resolution))),
        last(_mm512_set1_ps(static_cast<float>(level.resolution - 1))),
        side(_mm512_set1_epi32(static_cast<int>(level.resolution + 1))),
        mask(_mm512_set1_epi32(static_cast<int>(level.n_entries - 1))),
        dense(level.dense),
        hash_add_x(level.hash_add_x) {}
  // The x + 1 corner's entry follows the x corner's (mod T for AddX; always for dense levels).
  bool x_pairs() const { return dense || hash_add_x; }
};

// Cells and fractions of 16 samples (p points at pos + s), the arithmetic of block_corners:
// cf = min(max(float(int32(p)), 0), last), f = min(max(p - cf, 0), 1). The operand order of
// max/min reproduces std::max(a, 0) / std::min(a, 1) also for NaN (they return a).
struct Cells16 {
  __m512i cell[3];
  __m512 frac[3][2];  // [axis][0: 1 - f, 1: f]
};

inline Cells16 cells16(const LevelLanes& lv, const float* p) {
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  Cells16 c;
  for (int a = 0; a < 3; ++a) {
    const __m512 x = _mm512_mul_ps(_mm512_loadu_ps(p + a * kBlockSize), lv.n);
    const __m512 truncated = _mm512_maskz_cvtepi32_ps(kAllLanes, _mm512_maskz_cvttps_epi32(kAllLanes, x));
    const __m512 cf = _mm512_maskz_min_ps(kAllLanes, _mm512_maskz_max_ps(kAllLanes, truncated, zero), lv.last);
    const __m512 f = _mm512_maskz_min_ps(kAllLanes, one, _mm512_maskz_max_ps(kAllLanes, zero, _mm512_sub_ps(x, cf)));
    c.cell[a] = _mm512_maskz_cvttps_epi32(kAllLanes, cf);
    c.frac[a][0] = _mm512_sub_ps(one, f);
    c.frac[a][1] = f;
  }
  return c;
}

// Entry index of corner k (offset bits k&1, k>>1&1, k>>2&1) as grid_index computes it.
inline __m512i corner_index16(const LevelLanes& lv, const Cells16& c, int k) {
  const __m512i x = _mm512_add_epi32(c.cell[0], _mm512_set1_epi32(k & 1));
  const __m512i y = _mm512_add_epi32(c.cell[1], _mm512_set1_epi32((k >> 1) & 1));
  const __m512i z = _mm512_add_epi32(c.cell[2], _mm512_set1_epi32((k >> 2) & 1));
  if (lv.dense) return _mm512_add_epi32(x, _mm512_mullo_epi32(lv.side, _mm512_add_epi32(y, _mm512_mullo_epi32(lv.side, z))));
  const __m512i hy = _mm512_mullo_epi32(y, _mm512_set1_epi32(static_cast<int>(2654435761u)));
  const __m512i hz = _mm512_mullo_epi32(z, _mm512_set1_epi32(static_cast<int>(805459861u)));
  const __m512i yz = _mm512_xor_si512(hy, hz);
  return _mm512_and_si512(lv.hash_add_x ? _mm512_add_epi32(x, yz) : _mm512_xor_si512(x, yz), lv.mask);
}

// Prefetches, for 16 samples, the entries of the corners with x offset 0 at a level: the x + 1
// corner's hashed index differs in the low bits only (x * 1 in either hash), so it shares the
// cache line 15 times in 16. Half the prefetch instructions of all 8 corners, most of the gain.
void prefetch_level_half(const LevelLanes& lv, const std::uint32_t* table, const float* p) {
  const Cells16 c = cells16(lv, p);
  alignas(64) std::uint32_t index[16];
  for (int k = 0; k < 8; k += 2) {
    _mm512_store_si512(index, corner_index16(lv, c, k));
    for (const std::uint32_t i : index) __builtin_prefetch(table + i, 0, 3);
  }
}

// Levels whose x + 1 corner is the entry after the x corner's (dense, GridHash::AddX): per
// (y, z) corner pair, two 8-lane 64-bit gathers fetch both x-corners of 16 samples (a 16-lane
// 32-bit gather per corner costs about as much as an 8-lane 64-bit one here: 4.1 vs 2.9 ns),
// then two permutes split them into the x and x + 1 entries. For AddX the x + 1 entry wraps
// to entry 0 when the x entry is the level's last (the load read the next level's first entry,
// or the table's padding): those lanes are patched.
void encode_level_pairs(const LevelLanes& lv, const std::uint32_t* table, const LevelLanes& next,
                        const std::uint32_t* next_table, const float* pos, float* out) {
  const __m512i low_dwords = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
  const __m512i high_dwords = _mm512_set_epi32(31, 29, 27, 25, 23, 21, 19, 17, 15, 13, 11, 9, 7, 5, 3, 1);
  const __m512i entry0 = _mm512_set1_epi32(static_cast<int>(table[0]));
  for (int s = 0; s < kBlockSize; s += 16) {
    if (next_table != nullptr) prefetch_level_half(next, next_table, pos + s);
    const Cells16 c = cells16(lv, pos + s);
    __m512 acc0 = _mm512_setzero_ps(), acc1 = _mm512_setzero_ps();
    for (int k = 0; k < 8; k += 2) {  // corners (0, y, z); (1, y, z) is k + 1
      const __m512i i0 = corner_index16(lv, c, k);
      const __m512i lo8 = _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), 0xFF,
                                                      _mm512_maskz_extracti64x4_epi64(0xF, i0, 0),
                                                      reinterpret_cast<const long long*>(table), 4);
      const __m512i hi8 = _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), 0xFF,
                                                      _mm512_maskz_extracti64x4_epi64(0xF, i0, 1),
                                                      reinterpret_cast<const long long*>(table), 4);
      const __m512i v0 = _mm512_permutex2var_epi32(lo8, low_dwords, hi8);
      __m512i v1 = _mm512_permutex2var_epi32(lo8, high_dwords, hi8);
      if (lv.hash_add_x) {
        const __mmask16 wrap = _mm512_cmpeq_epi32_mask(i0, lv.mask);
        if (wrap != 0) v1 = _mm512_mask_mov_epi32(v1, wrap, entry0);
      }
      const __m512 wyz = _mm512_mul_ps(c.frac[1][(k >> 1) & 1], c.frac[2][(k >> 2) & 1]);
      const __m512 w0 = _mm512_mul_ps(c.frac[0][0], wyz), w1 = _mm512_mul_ps(c.frac[0][1], wyz);
      acc0 = _mm512_fmadd_ps(w0, widen_half<false>(v0), acc0);
      acc1 = _mm512_fmadd_ps(w0, widen_half<true>(v0), acc1);
      acc0 = _mm512_fmadd_ps(w1, widen_half<false>(v1), acc0);
      acc1 = _mm512_fmadd_ps(w1, widen_half<true>(v1), acc1);
    }
    _mm512_storeu_ps(out + s, acc0);
    _mm512_storeu_ps(out + kBlockSize + s, acc1);
  }
}

// 16 samples at a time, everything in registers: per corner one 32-bit gather fetches both
// features; the low and high halves are widened with VCVTPH2PS. The next level's entries of
// the same 16 samples are prefetched first (next_table null: none), so its misses overlap
// this level's gathers. Levels with paired x-corners take encode_level_pairs.
void encode_level_half(const GridLevel& level, const std::uint32_t* table, const GridLevel& next_level,
                       const std::uint32_t* next_table, const float* pos, float* out) {
  const LevelLanes lv(level), next(next_level);
  if (lv.x_pairs()) return encode_level_pairs(lv, table, next, next_table, pos, out);
  for (int s = 0; s < kBlockSize; s += 16) {
    if (next_table != nullptr) prefetch_level_half(next, next_table, pos + s);
    const Cells16 c = cells16(lv, pos + s);
    __m512 acc0 = _mm512_setzero_ps(), acc1 = _mm512_setzero_ps();
    for (int k = 0; k < 8; ++k) {
      const __m512 w = _mm512_mul_ps(_mm512_mul_ps(c.frac[0][k & 1], c.frac[1][(k >> 1) & 1]), c.frac[2][(k >> 2) & 1]);
      const __m512i v =
          _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), kAllLanes, corner_index16(lv, c, k), table, 4);
      acc0 = _mm512_fmadd_ps(w, widen_half<false>(v), acc0);
      acc1 = _mm512_fmadd_ps(w, widen_half<true>(v), acc1);
    }
    _mm512_storeu_ps(out + s, acc0);
    _mm512_storeu_ps(out + kBlockSize + s, acc1);
  }
}

#else

// Portable path: block_corners (F = 1 addressing: one uint32 per entry; it prefetches the
// level's own entries) then a scalar sum.
void encode_level_half(const GridLevel& level, const std::uint32_t* table, const GridLevel&, const std::uint32_t*,
                       const float* pos, float* out) {
  BlockCorners bc;
  block_corners<1, false>(level, pos, table, bc);
  for (int s = 0; s < kBlockSize; ++s) {
    float acc0 = 0.0f, acc1 = 0.0f;
    for (int k = 0; k < 8; ++k) {
      const std::uint32_t entry = table[bc.at[k][s]];
      acc0 += bc.weight[k][s] * feature_lo(entry);
      acc1 += bc.weight[k][s] * feature_hi(entry);
    }
    out[s] = acc0;
    out[kBlockSize + s] = acc1;
  }
}

#endif

}  // namespace

std::uint16_t half_from_float_bits(float x) {
  const auto bits = std::bit_cast<std::uint32_t>(x);
  const auto sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
  const std::uint32_t abs = bits & 0x7fffffffu;
  if (abs > 0x7f800000u)  // NaN: quiet, top mantissa bits kept (as VCVTPS2PH)
    return static_cast<std::uint16_t>(sign | 0x7e00u | (abs >> 13));
  const auto round_shift = [](std::uint32_t m, int shift) {  // m >> shift, to nearest even
    const std::uint32_t q = m >> shift, rem = m & ((1u << shift) - 1), half = 1u << (shift - 1);
    return q + ((rem > half || (rem == half && (q & 1u))) ? 1u : 0u);
  };
  if (abs >= 0x38800000u) {  // >= 2^-14: normal binary16 unless it rounds past 65504
    const std::uint32_t h = round_shift(abs - 0x38000000u, 13);  // exponent rebiased 127 -> 15
    return static_cast<std::uint16_t>(sign | std::min(h, 0x7c00u));
  }
  if (abs <= 0x33000000u) return sign;  // <= 2^-25: rounds to (signed) zero
  // Subnormal binary16: units of 2^-24. The float is mant * 2^(e - 150), e <= 112.
  const std::uint32_t mant = (abs & 0x7fffffu) | 0x800000u;
  const int shift = 126 - static_cast<int>(abs >> 23);  // 14 ... 24
  return static_cast<std::uint16_t>(sign | round_shift(mant, shift));  // may round up to 2^-14: correct
}

float float_from_half_bits(std::uint16_t h) {
  const std::uint32_t sign = (std::uint32_t{h} & 0x8000u) << 16;
  const std::uint32_t exponent = (h >> 10) & 0x1fu, mant = h & 0x3ffu;
  if (exponent == 0) {  // zero or subnormal: mant * 2^-24, exact in float
    const float v = static_cast<float>(mant) * 0x1p-24f;
    return std::bit_cast<float>(sign | std::bit_cast<std::uint32_t>(v));
  }
  if (exponent == 31) return std::bit_cast<float>(sign | 0x7f800000u | (mant << 13));  // inf, NaN
  return std::bit_cast<float>(sign | ((exponent + 112u) << 23) | (mant << 13));
}

std::uint16_t half_from_float(float x) {
#if defined(__F16C__)
  return _cvtss_sh(x, _MM_FROUND_TO_NEAREST_INT);
#else
  return half_from_float_bits(x);
#endif
}

float float_from_half(std::uint16_t h) {
#if defined(__F16C__)
  return _cvtsh_ss(h);
#else
  return float_from_half_bits(h);
#endif
}

void hash_grid_pack_half(const ParamLayout& layout, const float* params, std::uint32_t* table) {
  const std::int64_t n = layout.n_grid_params / kHalfGridFeatures;
  std::int64_t e = 0;
#if defined(__F16C__)
  // 8 floats (4 entries) a step: binary16 lanes in memory order are exactly the packing.
  for (; e + 4 <= n; e += 4) {
    const __m128i h = _mm256_cvtps_ph(_mm256_loadu_ps(params + 2 * e), _MM_FROUND_TO_NEAREST_INT);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(table + e), h);
  }
#endif
  for (; e < n; ++e)
    table[e] = std::uint32_t{half_from_float(params[2 * e])} | (std::uint32_t{half_from_float(params[2 * e + 1])} << 16);
}

void hash_grid_encode_block_half(const FieldConfig& config, const ParamLayout& layout, const std::uint32_t* table,
                                 const float* pos, float* enc) {
  ADF_CHECK(config.n_features_per_level == kHalfGridFeatures, "fp16 grid: needs 2 features per level");
  for (int l = 0; l < config.n_levels; ++l) {
    const GridLevel& level = layout.levels[static_cast<std::size_t>(l)];
    // Prefetch only into hashed levels: the dense ones are small and cache-resident.
    const GridLevel& next = layout.levels[static_cast<std::size_t>(std::min(l + 1, config.n_levels - 1))];
    const bool prefetch = l + 1 < config.n_levels && !next.dense;
    encode_level_half(level, table + level.offset / kHalfGridFeatures, next,
                      prefetch ? table + next.offset / kHalfGridFeatures : nullptr, pos,
                      enc + static_cast<std::size_t>(l) * kHalfGridFeatures * kBlockSize);
  }
}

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
