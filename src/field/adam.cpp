#include "adf/field/adam.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/hash_grid.h"

namespace adf::field {

void AdamOptions::check() const {
  auto require = [](bool ok, const char* field, const std::string& what) {
    if (!ok) throw_input_error("AdamOptions", field, what);
  };
  require(learning_rate > 0.0f && std::isfinite(learning_rate), "learning_rate", "expected > 0");
  require(beta1 >= 0.0f && beta1 < 1.0f, "beta1", "expected in [0, 1)");
  require(beta2 >= 0.0f && beta2 < 1.0f, "beta2", "expected in [0, 1)");
  require(epsilon >= 0.0f, "epsilon", "expected >= 0");
  require(l2_reg >= 0.0f, "l2_reg", "expected >= 0");
  require(decay_start >= 0, "decay_start", "expected >= 0");
  require(decay_interval >= 0, "decay_interval", "expected >= 0 (0 disables decay)");
  require(decay_base > 0.0f && decay_base <= 1.0f, "decay_base", "expected in (0, 1]");
}

Adam::Adam(const ParamLayout& layout, const AdamOptions& options)
    : options_(options), n_grid_(layout.n_grid_params), n_params_(layout.n_params()) {
  options_.check();
  m_.assign(static_cast<std::size_t>(n_params_), 0.0f);
  v_.assign(static_cast<std::size_t>(n_params_), 0.0f);
}

float Adam::learning_rate_at(std::int64_t step) const {
  if (options_.decay_interval == 0 || step < options_.decay_start) return options_.learning_rate;
  const auto k = static_cast<double>((step - options_.decay_start) / options_.decay_interval);
  return static_cast<float>(static_cast<double>(options_.learning_rate) * std::pow(static_cast<double>(options_.decay_base), k));
}

namespace {

struct StepConstants {
  float beta1, beta2, one_minus_beta1, one_minus_beta2, lr_t, epsilon;
};

// Grid entries: skipped (moments included) where the gradient is exactly zero.
void step_sparse(const StepConstants& k, float* __restrict p, const float* __restrict g, float* __restrict m,
                 float* __restrict v, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) {
    const float gi = g[i];
    const float mi = k.beta1 * m[i] + k.one_minus_beta1 * gi;
    const float vi = k.beta2 * v[i] + k.one_minus_beta2 * gi * gi;
    const float pi = p[i] - k.lr_t * mi / (std::sqrt(vi) + k.epsilon);
    const bool live = gi != 0.0f;
    m[i] = live ? mi : m[i];
    v[i] = live ? vi : v[i];
    p[i] = live ? pi : p[i];
  }
}

// MLP weights: always stepped, with L2 regularisation added to the gradient.
void step_dense(const StepConstants& k, float l2, float* __restrict p, const float* __restrict g,
                float* __restrict m, float* __restrict v, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) {
    const float gi = g[i] + l2 * p[i];
    const float mi = k.beta1 * m[i] + k.one_minus_beta1 * gi;
    const float vi = k.beta2 * v[i] + k.one_minus_beta2 * gi * gi;
    m[i] = mi;
    v[i] = vi;
    p[i] -= k.lr_t * mi / (std::sqrt(vi) + k.epsilon);
  }
}

}  // namespace

void Adam::step(std::span<float> params, const Gradients& grads) {
  ADF_CHECK(static_cast<std::int64_t>(params.size()) == n_params_ &&
                static_cast<std::int64_t>(grads.values.size()) == n_params_ && grads.n_grid == n_grid_,
            "Adam::step: parameter or gradient size differs from the layout");
  ++step_;
  const double t = static_cast<double>(step_);
  const double correction = std::sqrt(1.0 - std::pow(static_cast<double>(options_.beta2), t)) /
                            (1.0 - std::pow(static_cast<double>(options_.beta1), t));
  const StepConstants k{options_.beta1,
                        options_.beta2,
                        1.0f - options_.beta1,
                        1.0f - options_.beta2,
                        static_cast<float>(static_cast<double>(learning_rate_at(step_)) * correction),
                        options_.epsilon};
  float* p = params.data();
  const float* g = grads.values.data();
  float* m = m_.data();
  float* v = v_.data();

  constexpr std::int64_t kChunk = std::int64_t{1} << kGradChunkLog2;
  const auto n_chunks = static_cast<std::int64_t>(grads.chunk_touched.size());
  parallel_for_ranges(0, n_chunks, 256, [&](std::int64_t c0, std::int64_t c1) {
    for (std::int64_t c = c0; c < c1; ++c) {
      if (!grads.chunk_touched[static_cast<std::size_t>(c)]) continue;
      const std::int64_t i0 = c * kChunk, i1 = std::min(n_grid_, i0 + kChunk);
      step_sparse(k, p + i0, g + i0, m + i0, v + i0, i1 - i0);
    }
  });
  const std::int64_t n_mlp = n_params_ - n_grid_;
  parallel_for_ranges(0, n_mlp, 4096, [&](std::int64_t i0, std::int64_t i1) {
    step_dense(k, options_.l2_reg, p + n_grid_ + i0, g + n_grid_ + i0, m + n_grid_ + i0, v + n_grid_ + i0, i1 - i0);
  });
}

}  // namespace adf::field
