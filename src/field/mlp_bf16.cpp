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

namespace {

// The rows x cols matrix a(r, c) = w[r * row_stride + c * col_stride], packed as pairs along c.
Bf16Matrix pack_pairs(const float* w, int rows, int cols, std::ptrdiff_t row_stride, std::ptrdiff_t col_stride) {
  Bf16Matrix m;
  m.rows = rows, m.cols = cols;
  const int np = m.n_pairs();
  m.pairs.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(np), 0u);
  for (int r = 0; r < rows; ++r)
    for (int p = 0; p < np; ++p) {
      const float* a = w + r * row_stride + 2 * p * col_stride;
      const std::uint32_t lo = bf16_from_float(a[0]);
      const std::uint32_t hi = 2 * p + 1 < cols ? bf16_from_float(a[col_stride]) : 0u;
      m.pairs[static_cast<std::size_t>(r) * static_cast<std::size_t>(np) + static_cast<std::size_t>(p)] = lo | (hi << 16);
    }
  return m;
}

}  // namespace

Bf16Matrix pack_bf16_matrix(const float* w, int rows, int cols) { return pack_pairs(w, rows, cols, cols, 1); }

Bf16Matrix pack_bf16_transposed(const float* w, int rows, int cols) { return pack_pairs(w, cols, rows, 1, cols); }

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

// kRelu: out = max(acc, 0); kMask: out = acc where mask > 0, else 0 (ReLU backward through the
// forward's post-ReLU values).
template <int RT, bool kRelu, bool kMask = false>
inline void tile(const std::uint32_t* w, int np, int r0, int s0, const std::uint32_t* packed, float* out,
                 const float* mask = nullptr) {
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
      const std::size_t at = static_cast<std::size_t>(r0 + r) * kBlockSize + static_cast<std::size_t>(s0 + 16 * j);
      if constexpr (kRelu) v = _mm512_maskz_max_ps(0xFFFF, v, _mm512_setzero_ps());
      if constexpr (kMask)
        v = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(_mm512_loadu_ps(mask + at), _mm512_setzero_ps(), _CMP_GT_OQ), v);
      _mm512_storeu_ps(out + at, v);
    }
}

// Output rows [0, rows) of m (rows <= m.rows).
template <bool kRelu, bool kMask = false>
void gemm(const Bf16Matrix& m, int rows, const std::uint32_t* packed, float* out, const float* mask = nullptr) {
  constexpr int kRT = 4;
  const int np = m.n_pairs();
  for (int s0 = 0; s0 < kBlockSize; s0 += kTileSamples) {
    int r0 = 0;
    for (; r0 + kRT <= rows; r0 += kRT) tile<kRT, kRelu, kMask>(m.pairs.data(), np, r0, s0, packed, out, mask);
    for (; r0 < rows; ++r0) tile<1, kRelu, kMask>(m.pairs.data(), np, r0, s0, packed, out, mask);
  }
}

std::uint32_t* packed_block(std::size_t n) {
  thread_local std::vector<std::uint32_t, AlignedAllocator<std::uint32_t>> packed;
  if (packed.size() < n) packed.resize(n);
  return packed.data();
}

// Rows of fp32 activations as bf16 rows in the same order (32 samples per 512 bits), for the
// weight gradient, whose pairs are neighbouring samples.
void rows_to_bf16(const float* in, int rows, std::uint16_t* out) {
  for (int r = 0; r < rows; ++r)
    for (int s = 0; s < kBlockSize; s += 32) {
      const std::size_t at = static_cast<std::size_t>(r) * kBlockSize + static_cast<std::size_t>(s);
      const __m512bh v = _mm512_cvtne2ps_pbh(_mm512_loadu_ps(in + at + 16), _mm512_loadu_ps(in + at));
      _mm512_storeu_si512(out + at, std::bit_cast<__m512i>(v));
    }
}

// dw tile rows [r0, r0+RT) x cols [k0, k0+KT): lane j of an accumulator sums samples 32q + 2j
// and 32q + 2j + 1 over the block.
template <int RT, int KT>
inline void dw_tile(const std::uint16_t* dout, const std::uint16_t* in, int cols, int r0, int k0, float* dw_lanes) {
  __m512 acc[RT][KT];
  for (int r = 0; r < RT; ++r)
    for (int k = 0; k < KT; ++k) acc[r][k] = _mm512_setzero_ps();
  for (int s = 0; s < kBlockSize; s += 32) {
    __m512bh d[RT];
    for (int r = 0; r < RT; ++r)
      d[r] = std::bit_cast<__m512bh>(_mm512_loadu_si512(dout + static_cast<std::size_t>(r0 + r) * kBlockSize + s));
    for (int k = 0; k < KT; ++k) {
      const __m512bh x = std::bit_cast<__m512bh>(_mm512_loadu_si512(in + static_cast<std::size_t>(k0 + k) * kBlockSize + s));
      for (int r = 0; r < RT; ++r) acc[r][k] = _mm512_dpbf16_ps(acc[r][k], d[r], x);
    }
  }
  for (int r = 0; r < RT; ++r)
    for (int k = 0; k < KT; ++k) {
      float* p = dw_lanes + (static_cast<std::size_t>(r0 + r) * cols + static_cast<std::size_t>(k0 + k)) * 16;
      _mm512_storeu_ps(p, _mm512_add_ps(_mm512_loadu_ps(p), acc[r][k]));
    }
}

template <int RT>
void dw_rows(const std::uint16_t* dout, const std::uint16_t* in, int cols, int r0, float* dw_lanes) {
  constexpr int kKT = 4;
  int k0 = 0;
  for (; k0 + kKT <= cols; k0 += kKT) dw_tile<RT, kKT>(dout, in, cols, r0, k0, dw_lanes);
  for (; k0 < cols; ++k0) dw_tile<RT, 1>(dout, in, cols, r0, k0, dw_lanes);
}

}  // namespace

void mlp_layer_forward_bf16(const Bf16Matrix& m, const float* in, float* out, Activation act) {
  std::uint32_t* packed = packed_block(static_cast<std::size_t>(m.n_pairs()) * kBlockSize);
  pack_inputs(in, m.cols, packed);
  if (act == Activation::relu)
    gemm<true>(m, m.rows, packed, out);
  else
    gemm<false>(m, m.rows, packed, out);
}

void mlp_layer_backward_input_bf16(const Bf16Matrix& wt, int din_rows, const float* dout, const float* relu_out,
                                   float* din) {
  ADF_CHECK(din_rows >= 0 && din_rows <= wt.rows, "mlp_layer_backward_input_bf16: din_rows beyond the fan-in");
  std::uint32_t* packed = packed_block(static_cast<std::size_t>(wt.n_pairs()) * kBlockSize);
  pack_inputs(dout, wt.cols, packed);
  if (relu_out)
    gemm<false, true>(wt, din_rows, packed, din, relu_out);
  else
    gemm<false>(wt, din_rows, packed, din);
}

void mlp_layer_accumulate_weight_gradient_bf16(const float* dout, int rows, const float* in, int cols,
                                               float* dw_lanes) {
  thread_local std::vector<std::uint16_t, AlignedAllocator<std::uint16_t>> d16, in16;
  const auto need_d = static_cast<std::size_t>(rows) * kBlockSize, need_in = static_cast<std::size_t>(cols) * kBlockSize;
  if (d16.size() < need_d) d16.resize(need_d);
  if (in16.size() < need_in) in16.resize(need_in);
  rows_to_bf16(dout, rows, d16.data());
  rows_to_bf16(in, cols, in16.data());
  constexpr int kRT = 4;
  int r0 = 0;
  for (; r0 + kRT <= rows; r0 += kRT) dw_rows<kRT>(d16.data(), in16.data(), cols, r0, dw_lanes);
  for (; r0 < rows; ++r0) dw_rows<1>(d16.data(), in16.data(), cols, r0, dw_lanes);
}

#else

void mlp_layer_forward_bf16(const Bf16Matrix&, const float*, float*, Activation) {
  ADF_CHECK(false, "mlp_layer_forward_bf16: this build has no AVX512-BF16 kernel (bf16_layers_supported())");
}

void mlp_layer_backward_input_bf16(const Bf16Matrix&, int, const float*, const float*, float*) {
  ADF_CHECK(false, "mlp_layer_backward_input_bf16: this build has no AVX512-BF16 kernel (bf16_layers_supported())");
}

void mlp_layer_accumulate_weight_gradient_bf16(const float*, int, const float*, int, float*) {
  ADF_CHECK(false,
            "mlp_layer_accumulate_weight_gradient_bf16: this build has no AVX512-BF16 kernel (bf16_layers_supported())");
}

#endif

}  // namespace adf::field
