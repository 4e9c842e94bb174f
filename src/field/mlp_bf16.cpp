#include "adf/field/mlp_bf16.h"

#include <bit>
#include <cstddef>

#include "adf/core/error.h"

#if defined(__AVX512BF16__) && defined(__AVX512F__) && !defined(ADF_FIELD_PORTABLE) && !defined(ADF_FIELD_NO_AVX512)
#define ADF_FIELD_BF16 1
#include <immintrin.h>
#else
#define ADF_FIELD_BF16 0
#endif

namespace adf::field {

bool bf16_layers_supported() { return ADF_FIELD_BF16 != 0; }

std::uint16_t bf16_from_float(float x) {
  const auto bits = std::bit_cast<std::uint32_t>(x);
  if ((bits & 0x7fffffffu) > 0x7f800000u) return static_cast<std::uint16_t>((bits >> 16) | 0x0040u);  // quiet NaN
  const std::uint32_t rounding = 0x7fffu + ((bits >> 16) & 1u);  // to nearest, ties to even
  return static_cast<std::uint16_t>((bits + rounding) >> 16);
}

float float_from_bf16(std::uint16_t h) { return std::bit_cast<float>(std::uint32_t{h} << 16); }

Bf16Matrix pack_bf16_matrix(const float* w, int rows, int cols) {
  Bf16Matrix m;
  m.rows = rows, m.cols = cols;
  const int np = m.n_pairs();
  m.pairs.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(np), 0u);
  for (int r = 0; r < rows; ++r)
    for (int p = 0; p < np; ++p) {
      const float* wr = w + static_cast<std::ptrdiff_t>(r) * cols;
      const std::uint32_t lo = bf16_from_float(wr[2 * p]);
      const std::uint32_t hi = 2 * p + 1 < cols ? bf16_from_float(wr[2 * p + 1]) : 0u;
      m.pairs[static_cast<std::size_t>(r) * static_cast<std::size_t>(np) + static_cast<std::size_t>(p)] = lo | (hi << 16);
    }
  return m;
}

#if ADF_FIELD_BF16

namespace {

constexpr int kTileVectors = 4;  // 64 samples per register tile
constexpr int kTileSamples = kTileVectors * 16;
static_assert(kBlockSize % kTileSamples == 0, "block must hold whole sample tiles");

// GCC 12's plain forms of VPMOVZXWD / VPSLLD below pass _mm512_undefined_epi32() and trip
// -Wmaybe-uninitialized; the zero-masked forms with a full mask are the same instructions.
// Input rows 2p and 2p + 1 as bf16 pairs per sample: packed[p][s] = bf16(in[2p][s]) | bf16(in[2p+1][s]) << 16.
void pack_inputs(const float* in, int cols, std::uint32_t* packed) {
  const int np = (cols + 1) / 2;
  for (int p = 0; p < np; ++p)
    for (int s = 0; s < kBlockSize; s += 16) {
      const __m512 a = _mm512_loadu_ps(in + static_cast<std::size_t>(2 * p) * kBlockSize + s);
      const __m512i lo = _mm512_maskz_cvtepu16_epi32(0xFFFF, std::bit_cast<__m256i>(_mm512_cvtneps_pbh(a)));
      __m512i pair = lo;
      if (2 * p + 1 < cols) {
        const __m512 b = _mm512_loadu_ps(in + static_cast<std::size_t>(2 * p + 1) * kBlockSize + s);
        const __m512i hi = _mm512_maskz_cvtepu16_epi32(0xFFFF, std::bit_cast<__m256i>(_mm512_cvtneps_pbh(b)));
        pair = _mm512_or_si512(lo, _mm512_maskz_slli_epi32(0xFFFF, hi, 16));
      }
      _mm512_storeu_si512(packed + static_cast<std::size_t>(p) * kBlockSize + s, pair);
    }
}

template <int RT, bool kRelu>
inline void tile(const std::uint32_t* w, int np, int r0, int s0, const std::uint32_t* packed, float* out) {
  __m512 acc[RT][kTileVectors];
  for (int r = 0; r < RT; ++r)
    for (int j = 0; j < kTileVectors; ++j) acc[r][j] = _mm512_setzero_ps();
  const std::uint32_t* wr = w + static_cast<std::ptrdiff_t>(r0) * np;
  for (int p = 0; p < np; ++p) {
    __m512bh x[kTileVectors];
    for (int j = 0; j < kTileVectors; ++j)
      x[j] = std::bit_cast<__m512bh>(_mm512_loadu_si512(packed + static_cast<std::size_t>(p) * kBlockSize + s0 + 16 * j));
    for (int r = 0; r < RT; ++r) {
      const __m512bh a = std::bit_cast<__m512bh>(_mm512_set1_epi32(static_cast<int>(wr[r * np + p])));
      for (int j = 0; j < kTileVectors; ++j) acc[r][j] = _mm512_dpbf16_ps(acc[r][j], a, x[j]);
    }
  }
  for (int r = 0; r < RT; ++r)
    for (int j = 0; j < kTileVectors; ++j) {
      __m512 v = acc[r][j];
      if constexpr (kRelu) v = _mm512_maskz_max_ps(0xFFFF, v, _mm512_setzero_ps());
      _mm512_storeu_ps(out + static_cast<std::size_t>(r0 + r) * kBlockSize + s0 + 16 * j, v);
    }
}

template <bool kRelu>
void gemm(const Bf16Matrix& m, const std::uint32_t* packed, float* out) {
  constexpr int kRT = 4;
  const int np = m.n_pairs();
  for (int s0 = 0; s0 < kBlockSize; s0 += kTileSamples) {
    int r0 = 0;
    for (; r0 + kRT <= m.rows; r0 += kRT) tile<kRT, kRelu>(m.pairs.data(), np, r0, s0, packed, out);
    for (; r0 < m.rows; ++r0) tile<1, kRelu>(m.pairs.data(), np, r0, s0, packed, out);
  }
}

}  // namespace

void mlp_layer_forward_bf16(const Bf16Matrix& m, const float* in, float* out, Activation act) {
  thread_local std::vector<std::uint32_t, AlignedAllocator<std::uint32_t>> packed;
  const auto need = static_cast<std::size_t>(m.n_pairs()) * kBlockSize;
  if (packed.size() < need) packed.resize(need);
  pack_inputs(in, m.cols, packed.data());
  if (act == Activation::relu)
    gemm<true>(m, packed.data(), out);
  else
    gemm<false>(m, packed.data(), out);
}

#else

void mlp_layer_forward_bf16(const Bf16Matrix&, const float*, float*, Activation) {
  ADF_CHECK(false, "mlp_layer_forward_bf16: this build has no AVX512-BF16 kernel (bf16_layers_supported())");
}

#endif

}  // namespace adf::field
