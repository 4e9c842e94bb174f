#pragma once
// Adam with Instant-NGP's settings (tiny-cuda-nn's Adam): lr 1e-2, beta1 0.9, beta2 0.99,
// eps 1e-15, L2 regularisation 1e-6 added to the gradient of MLP weights only, bias correction
// by the global step count. As in tiny-cuda-nn, grid entries whose gradient is exactly zero
// this step are left untouched (moments included), so the step visits only grid chunks that
// received gradient; the MLP weights are always stepped.
#include <cstdint>
#include <span>
#include <vector>

#include "adf/field/adam_options.h"
#include "adf/field/field_config.h"
#include "adf/field/gradient_buffer.h"
#include "adf/field/aligned_allocator.h"
#include "adf/field/simd.h"

namespace adf::field {

class Adam {
 public:
  Adam(const ParamLayout& layout, const AdamOptions& options);

  // One step: params -= lr_t m_hat / (sqrt(v_hat) + eps). params has layout.n_params() floats.
  void step(std::span<float> params, const Gradients& grads);

  std::int64_t step_count() const { return step_; }
  // Learning rate used by step number `step` (1-based), before bias correction.
  float learning_rate_at(std::int64_t step) const;
  const AdamOptions& options() const { return options_; }

 private:
  AdamOptions options_;
  std::int64_t n_grid_ = 0;
  std::int64_t n_params_ = 0;
  std::int64_t step_ = 0;
  std::vector<float, AlignedAllocator<float>> m_, v_;
};

}  // namespace adf::field
