#pragma once
// bfloat16 layers (AVX512-BF16's VDPBF16PS: 32 products per instruction, twice the fp32 FMA's
// 16): the three kernels of mlp.h, for inference (RadianceField::freeze_inference_network) and
// training (freeze_training_network). Both factors of every product are rounded to bf16 (8
// significant bits, round to nearest even); products are summed in fp32. Same layouts and
// contracts as mlp.h: activations are SoA rows a[row * kBlockSize + s], weights row-major.
//
// Accuracy: each factor is rounded by <= 2^-8 of itself, so an output differs from the fp32
// layer's by <= 2^-7 of sum |w x| (tested; ~2e-3 relative rms on random layers);
// docs/benchmarks.md has what that does to renders, training and labels.
//
// Without AVX512-BF16 (another CPU, or a build without -march=native) bf16_layers_supported()
// is false and RadianceField keeps its fp32 layers; the packing below still works everywhere.
#include <cstdint>
#include <vector>

#include "adf/field/aligned_allocator.h"
#include "adf/field/mlp.h"

namespace adf::field {

// Whether this build has the bf16 kernel.
bool bf16_layers_supported();

// Round to nearest even (NaN kept quiet), as VCVTNEPS2BF16.
std::uint16_t bf16_from_float(float x);
float float_from_bf16(std::uint16_t h);

// A weight matrix as bf16 pairs along the input: pair p of row r packs w[r][2p] (low half) and
// w[r][2p + 1] (high half; 0 past an odd fan-in) in one uint32.
struct Bf16Matrix {
  int rows = 0, cols = 0;
  std::vector<std::uint32_t, AlignedAllocator<std::uint32_t>> pairs;  // [row][(cols + 1) / 2]
  int n_pairs() const { return (cols + 1) / 2; }
};
Bf16Matrix pack_bf16_matrix(const float* w, int rows, int cols);
// The transpose of the rows x cols matrix w, packed: m.rows = cols, m.cols = rows, pair p of
// row k packs w[2p][k] and w[2p + 1][k] (backward through the layer).
Bf16Matrix pack_bf16_transposed(const float* w, int rows, int cols);

// out[r][s] = act(sum_k bf16(w[r][k]) bf16(in[k][s])) for r < m.rows, k < m.cols, all
// kBlockSize samples. Requires bf16_layers_supported().
void mlp_layer_forward_bf16(const Bf16Matrix& m, const float* in, float* out, Activation act);

// din[k][s] = sum_r bf16(w[r][k]) bf16(dout[r][s]) for k < din_rows (<= wt.rows), with
// wt = pack_bf16_transposed(w, rows, cols); zeroed where relu_out <= 0 when relu_out is given
// (mlp_layer_backward_input's contract). Requires bf16_layers_supported().
void mlp_layer_backward_input_bf16(const Bf16Matrix& wt, int din_rows, const float* dout, const float* relu_out,
                                   float* din);

// dw_lanes[(r * cols + k) * 16 + j] += sum over the block's samples s with s mod 32 in {2j, 2j + 1}
// of bf16(dout[r][s]) bf16(in[k][s]): mlp_layer_accumulate_weight_gradient's lane partial sums
// (16 lanes, AVX-512) with another split of the samples among the lanes, which the reduction's
// sum over lanes does not see. Requires bf16_layers_supported().
void mlp_layer_accumulate_weight_gradient_bf16(const float* dout, int rows, const float* in, int cols,
                                               float* dw_lanes);

}  // namespace adf::field
