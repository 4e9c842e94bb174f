#include "adf/field/mlp.h"

#include <cstddef>

#include "adf/field/simd.h"

namespace adf::field {
namespace {

// Register tiles. A forward tile keeps kGemmRows x kTileVectors accumulators plus kTileVectors
// inputs and a broadcast in registers, a weight-gradient tile kDwRows x kDwCols accumulators
// plus kDwRows gradients and an input: 4 x 4 fills AVX-512's 32 registers; AVX2 has 16, where
// 4 x 4 spills, so its tiles are 4 x 2 (forward: 8 + 2 + 1, gradient: 8 + 4 + 1). The tile shape
// changes no summation order: every build's results are the same with either.
constexpr int kTileVectors = kLanes == 16 ? 4 : 2;  // samples per tile: kTileVectors * kLanes
constexpr int kTileSamples = kTileVectors * kLanes;
constexpr int kGemmRows = 4;
constexpr int kDwRows = 4;
constexpr int kDwCols = kLanes == 16 ? 4 : 2;
static_assert(kBlockSize % kTileSamples == 0, "block must hold whole sample tiles");

inline std::size_t row(int r) { return static_cast<std::size_t>(r) * kBlockSize; }

// out rows [r0, r0+RT) for samples [s0, s0+kTileSamples): out[r][s] = sum_k a(r, k) in[k][s] with
// a(r, k) = w[r * row_stride + k * col_stride].
template <int RT, bool kRelu, bool kMask>
inline void gemm_tile(const float* w, std::ptrdiff_t row_stride, std::ptrdiff_t col_stride, int inner, int r0,
                      int s0, const float* in, float* out, const float* mask) {
  VFloat acc[RT][kTileVectors];
  for (int r = 0; r < RT; ++r)
    for (int j = 0; j < kTileVectors; ++j) acc[r][j] = VFloat::zero();
  const float* wr = w + r0 * row_stride;
  for (int k = 0; k < inner; ++k) {
    VFloat x[kTileVectors];
    for (int j = 0; j < kTileVectors; ++j) x[j] = VFloat::load(in + row(k) + s0 + j * kLanes);
    const float* wk = wr + k * col_stride;
    for (int r = 0; r < RT; ++r) {
      const VFloat a = VFloat::broadcast(wk[r * row_stride]);
      for (int j = 0; j < kTileVectors; ++j) acc[r][j] = fma(a, x[j], acc[r][j]);
    }
  }
  for (int r = 0; r < RT; ++r) {
    for (int j = 0; j < kTileVectors; ++j) {
      VFloat v = acc[r][j];
      const std::size_t at = row(r0 + r) + static_cast<std::size_t>(s0 + j * kLanes);
      if constexpr (kRelu) v = max(v, VFloat::zero());
      if constexpr (kMask) v = relu_backward(v, VFloat::load(mask + at));
      v.store(out + at);
    }
  }
}

template <bool kRelu, bool kMask>
void gemm(const float* w, std::ptrdiff_t row_stride, std::ptrdiff_t col_stride, int rows, int inner,
          const float* in, float* out, const float* mask) {
  constexpr int kRT = kGemmRows;
  for (int s0 = 0; s0 < kBlockSize; s0 += kTileSamples) {
    int r0 = 0;
    for (; r0 + kRT <= rows; r0 += kRT)
      gemm_tile<kRT, kRelu, kMask>(w, row_stride, col_stride, inner, r0, s0, in, out, mask);
    for (; r0 < rows; ++r0) gemm_tile<1, kRelu, kMask>(w, row_stride, col_stride, inner, r0, s0, in, out, mask);
  }
}

// dw tile rows [r0, r0+RT) x cols [k0, k0+KT), lane partial sums over the whole block.
template <int RT, int KT>
inline void dw_tile(const float* dout, const float* in, int cols, int r0, int k0, float* dw_lanes) {
  VFloat acc[RT][KT];
  for (int r = 0; r < RT; ++r)
    for (int k = 0; k < KT; ++k) acc[r][k] = VFloat::zero();
  for (int s = 0; s < kBlockSize; s += kLanes) {
    VFloat d[RT];
    for (int r = 0; r < RT; ++r) d[r] = VFloat::load(dout + row(r0 + r) + s);
    for (int k = 0; k < KT; ++k) {
      const VFloat x = VFloat::load(in + row(k0 + k) + s);
      for (int r = 0; r < RT; ++r) acc[r][k] = fma(d[r], x, acc[r][k]);
    }
  }
  for (int r = 0; r < RT; ++r) {
    for (int k = 0; k < KT; ++k) {
      float* p = dw_lanes + (static_cast<std::size_t>(r0 + r) * cols + static_cast<std::size_t>(k0 + k)) * kLanes;
      (VFloat::load(p) + acc[r][k]).store(p);
    }
  }
}

template <int RT>
void dw_rows(const float* dout, const float* in, int cols, int r0, float* dw_lanes) {
  constexpr int kKT = kDwCols;
  int k0 = 0;
  for (; k0 + kKT <= cols; k0 += kKT) dw_tile<RT, kKT>(dout, in, cols, r0, k0, dw_lanes);
  for (; k0 < cols; ++k0) dw_tile<RT, 1>(dout, in, cols, r0, k0, dw_lanes);
}

}  // namespace

void mlp_layer_forward(const float* w, int rows, int cols, const float* in, float* out, Activation act) {
  if (act == Activation::relu)
    gemm<true, false>(w, cols, 1, rows, cols, in, out, nullptr);
  else
    gemm<false, false>(w, cols, 1, rows, cols, in, out, nullptr);
}

void mlp_layer_backward_input(const float* w, int rows, int cols, int din_rows, const float* dout,
                              const float* relu_out, float* din) {
  // din = w^T dout: output row k reads column k of w, i.e. a(k, r) = w[r * cols + k].
  if (relu_out)
    gemm<false, true>(w, 1, cols, din_rows, rows, dout, din, relu_out);
  else
    gemm<false, false>(w, 1, cols, din_rows, rows, dout, din, nullptr);
}

void mlp_layer_accumulate_weight_gradient(const float* dout, int rows, const float* in, int cols,
                                          float* dw_lanes) {
  constexpr int kRT = kDwRows;
  int r0 = 0;
  for (; r0 + kRT <= rows; r0 += kRT) dw_rows<kRT>(dout, in, cols, r0, dw_lanes);
  for (; r0 < rows; ++r0) dw_rows<1>(dout, in, cols, r0, dw_lanes);
}

}  // namespace adf::field
