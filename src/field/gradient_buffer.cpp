#include "adf/field/gradient_buffer.h"

#include <algorithm>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/hash_grid.h"

namespace adf::field {
namespace {

constexpr std::int64_t kChunk = std::int64_t{1} << kGradChunkLog2;

std::int64_t chunk_count(std::int64_t n_grid) { return (n_grid + kChunk - 1) / kChunk; }

}  // namespace

void GradientBuffer::allocate(const ParamLayout& layout) {
  grid_.assign(static_cast<std::size_t>(layout.n_grid_params), 0.0f);
  touched_.assign(static_cast<std::size_t>(chunk_count(layout.n_grid_params)), 0);
  mlp_lanes_.assign(static_cast<std::size_t>(layout.n_mlp_params) * kLanes, 0.0f);
}

void GradientBuffer::clear() {
  const std::int64_t n = n_grid();
  for (std::int64_t c = 0; c < n_chunks(); ++c) {
    if (!touched_[static_cast<std::size_t>(c)]) continue;
    std::fill(grid_.begin() + c * kChunk, grid_.begin() + std::min(n, (c + 1) * kChunk), 0.0f);
    touched_[static_cast<std::size_t>(c)] = 0;
  }
  std::fill(mlp_lanes_.begin(), mlp_lanes_.end(), 0.0f);
}

void Gradients::allocate(const ParamLayout& layout) {
  values.assign(static_cast<std::size_t>(layout.n_params()), 0.0f);
  chunk_touched.assign(static_cast<std::size_t>(chunk_count(layout.n_grid_params)), 0);
  n_grid = layout.n_grid_params;
}

void reduce_gradients(std::span<GradientBuffer> buffers, Gradients& out) {
  ADF_CHECK(!buffers.empty(), "reduce_gradients needs at least one buffer");
  const std::int64_t n_grid = buffers[0].n_grid();
  const std::int64_t n_mlp = buffers[0].n_mlp();
  for (const GradientBuffer& b : buffers)
    ADF_CHECK(b.n_grid() == n_grid && b.n_mlp() == n_mlp, "gradient buffers of different layouts");
  ADF_CHECK(out.n_grid == n_grid && static_cast<std::int64_t>(out.values.size()) == n_grid + n_mlp,
            "Gradients not allocated for this layout");

  float* dst = out.values.data();
  const std::int64_t n_chunks = buffers[0].n_chunks();
  parallel_for_ranges(0, n_chunks, 512, [&](std::int64_t c_begin, std::int64_t c_end) {
    for (std::int64_t c = c_begin; c < c_end; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      bool any = false;
      for (GradientBuffer& b : buffers) any |= b.chunk_touched()[cu] != 0;
      const std::int64_t i0 = c * kChunk, i1 = std::min(n_grid, i0 + kChunk);
      if (!any) {
        if (out.chunk_touched[cu]) std::fill(dst + i0, dst + i1, 0.0f);
        out.chunk_touched[cu] = 0;
        continue;
      }
      std::fill(dst + i0, dst + i1, 0.0f);
      for (GradientBuffer& b : buffers) {  // fixed order: buffer 0, 1, ...
        if (!b.chunk_touched()[cu]) continue;
        float* src = b.grid();
        for (std::int64_t i = i0; i < i1; ++i) {
          dst[i] += src[i];
          src[i] = 0.0f;
        }
        b.chunk_touched()[cu] = 0;
      }
      out.chunk_touched[cu] = 1;
    }
  });

  parallel_for_ranges(0, n_mlp, 1024, [&](std::int64_t w_begin, std::int64_t w_end) {
    for (std::int64_t w = w_begin; w < w_end; ++w) {
      float sum = 0.0f;
      for (GradientBuffer& b : buffers) {
        float* lanes = b.mlp_lanes() + w * kLanes;
        float s = 0.0f;
        for (int j = 0; j < kLanes; ++j) {
          s += lanes[j];
          lanes[j] = 0.0f;
        }
        sum += s;
      }
      dst[n_grid + w] = sum;
    }
  });
}

}  // namespace adf::field
