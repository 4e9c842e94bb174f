#pragma once
// The settings of the optimiser (adam.h), apart from its state: TrainOptions holds them
// (train_options.h).
#include <cstdint>

namespace adf::field {

struct AdamOptions {
  float learning_rate = 1e-2f;
  float beta1 = 0.9f;
  float beta2 = 0.99f;
  float epsilon = 1e-15f;
  float l2_reg = 1e-6f;  // MLP weights only
  // Optional exponential decay: lr * decay_base^floor((step - decay_start) / decay_interval)
  // for step >= decay_start; decay_interval == 0 disables it.
  std::int64_t decay_start = 0;
  std::int64_t decay_interval = 0;
  float decay_base = 0.33f;

  void check() const;  // InputError naming the bad field
};

}  // namespace adf::field
