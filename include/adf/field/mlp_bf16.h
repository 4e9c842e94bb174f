#pragma once
// Inference-only bfloat16 layers (AVX512-BF16's VDPBF16PS: 32 products per instruction, twice
// the fp32 FMA's 16). Weights and input activations are rounded to bf16 (8 significant bits,
// round to nearest even); products are summed in fp32. Same layout and contract as
// mlp_layer_forward (mlp.h): activations are SoA rows a[row * kBlockSize + s], weights row-major.
//
// Accuracy: each factor is rounded by <= 2^-8 of itself, so an output differs from the fp32
// layer's by <= 2^-7 of sum |w x| (tested; ~2e-3 relative rms on random layers);
// docs/benchmarks.md has what that does to renders and labels.
// Training never uses it (RadianceField::freeze_inference_network).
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

// out[r][s] = act(sum_k bf16(w[r][k]) bf16(in[k][s])) for r < m.rows, k < m.cols, all
// kBlockSize samples. Requires bf16_layers_supported().
void mlp_layer_forward_bf16(const Bf16Matrix& m, const float* in, float* out, Activation act);

}  // namespace adf::field
