#pragma once
// Per-thread parameter gradients and their fixed-order reduction.
//
// Each worker accumulates into its own GradientBuffer (no atomics). The grid part is a dense
// array indexed like the parameter vector plus one "touched" byte per chunk of
// 2^kGradChunkLog2 floats; the MLP part holds kLanes partial sums per weight. reduce_gradients
// sums buffers in index order (deterministic for a fixed buffer count and a fixed assignment of
// samples to buffers), visiting only chunks some buffer touched, and clears the buffers.
#include <cstdint>
#include <span>
#include <vector>

#include "adf/field/field_config.h"
#include "adf/field/aligned_allocator.h"
#include "adf/field/simd.h"

namespace adf::field {

class GradientBuffer {
 public:
  GradientBuffer() = default;
  explicit GradientBuffer(const ParamLayout& layout) { allocate(layout); }
  // Sizes for the layout, all zero. Allocates: call once per worker, not per step.
  void allocate(const ParamLayout& layout);
  // Zeroes what was written since the last clear (touched chunks and the MLP lanes).
  void clear();

  float* grid() { return grid_.data(); }
  std::uint8_t* chunk_touched() { return touched_.data(); }
  float* mlp_lanes() { return mlp_lanes_.data(); }
  std::int64_t n_grid() const { return static_cast<std::int64_t>(grid_.size()); }
  std::int64_t n_chunks() const { return static_cast<std::int64_t>(touched_.size()); }
  std::int64_t n_mlp() const { return static_cast<std::int64_t>(mlp_lanes_.size()) / kLanes; }

 private:
  std::vector<float, AlignedAllocator<float>> grid_;
  std::vector<std::uint8_t> touched_;
  std::vector<float, AlignedAllocator<float>> mlp_lanes_;
};

// Summed gradients, laid out like the parameter vector. chunk_touched[c] says whether grid chunk
// c received any contribution this step; grid values outside touched chunks are zero.
struct Gradients {
  std::vector<float, AlignedAllocator<float>> values;
  std::vector<std::uint8_t> chunk_touched;
  std::int64_t n_grid = 0;
  void allocate(const ParamLayout& layout);
};

// out = sum of buffers (in index order); the buffers are cleared. Runs in parallel over chunks.
void reduce_gradients(std::span<GradientBuffer> buffers, Gradients& out);

}  // namespace adf::field
