#pragma once
// Fully connected layers without biases over one block of samples (tiny-cuda-nn's
// FullyFusedMLP without the GPU). Activations are SoA rows: a[row * kBlockSize + s].
// Weights are row-major w[out * fan_in + in]. The kernels are register-tiled GEMMs: a tile of
// output rows times 32 samples stays in registers while the inner dimension streams.
#include "adf/field/field_config.h"

namespace adf::field {

enum class Activation { none, relu };

// out[r][s] = act(sum_k w[r][k] in[k][s]) for r < rows, k < cols.
void mlp_layer_forward(const float* w, int rows, int cols, const float* in, float* out, Activation act);

// din[k][s] = sum_r w[r][k] dout[r][s] for k < din_rows (<= cols); when relu_out is given
// (the post-ReLU forward values of din's layer), din is zeroed where relu_out <= 0.
void mlp_layer_backward_input(const float* w, int rows, int cols, int din_rows, const float* dout,
                              const float* relu_out, float* din);

// dw_lanes[(r * cols + k) * kLanes + j] += sum over samples s = j (mod kLanes) of
// dout[r][s] in[k][s]. Lane partial sums avoid a horizontal add per block; the reduction
// step sums the lanes.
void mlp_layer_accumulate_weight_gradient(const float* dout, int rows, const float* in, int cols,
                                          float* dw_lanes);

}  // namespace adf::field
