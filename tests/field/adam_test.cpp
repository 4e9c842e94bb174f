#include "adf/field/adam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "adf/core/error.h"
#include "adf/field/hash_grid.h"

namespace adf::field {
namespace {

// A tiny layout: one 4^3 dense grid level and small matrices.
ParamLayout tiny_layout() {
  FieldConfig c;
  c.n_levels = 1;
  c.base_resolution = 3;
  c.finest_resolution_base = 3.0;
  c.log2_hashmap_size = 8;
  c.density_hidden_width = 4;
  c.geo_feature_dims = 2;
  c.color_hidden_width = 4;
  c.color_hidden_layers = 1;
  return ParamLayout::build(c);
}

void mark_all_touched(Gradients& g) { std::fill(g.chunk_touched.begin(), g.chunk_touched.end(), 1); }

TEST(Adam, ConvergesOnConvexQuadratic) {
  const ParamLayout layout = tiny_layout();
  const auto n = static_cast<std::size_t>(layout.n_params());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> target_dist(-2.0f, 2.0f), curv_dist(0.5f, 20.0f);
  std::vector<float> target(n), curvature(n), params(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    target[i] = target_dist(rng);
    curvature[i] = curv_dist(rng);
  }
  AdamOptions options;
  options.l2_reg = 0.0f;  // the minimiser is then exactly `target`
  options.decay_start = 600;
  options.decay_interval = 100;
  options.decay_base = 0.5f;
  Adam adam(layout, options);
  Gradients g;
  g.allocate(layout);
  for (int step = 0; step < 2000; ++step) {
    // L = sum_i c_i / 2 (p_i - t_i)^2
    for (std::size_t i = 0; i < n; ++i) g.values[i] = curvature[i] * (params[i] - target[i]);
    mark_all_touched(g);
    adam.step(params, g);
  }
  EXPECT_EQ(adam.step_count(), 2000);
  for (std::size_t i = 0; i < n; ++i)
    // 1e-3: after the decay the step size is lr * 0.5^14 ~ 6e-7, far below this bound; without
    // convergence the error would be of order the initial distance (up to 2).
    EXPECT_NEAR(params[i], target[i], 1e-3) << "param " << i;
}

TEST(Adam, WeightDecayAppliesToMlpWeightsOnly) {
  const ParamLayout layout = tiny_layout();
  const auto n = static_cast<std::size_t>(layout.n_params());
  const auto n_grid = static_cast<std::size_t>(layout.n_grid_params);
  std::vector<float> params(n, 0.5f);
  AdamOptions options;
  options.l2_reg = 0.1f;
  Adam adam(layout, options);
  Gradients g;
  g.allocate(layout);  // all gradients zero
  mark_all_touched(g);
  adam.step(params, g);
  for (std::size_t i = 0; i < n_grid; ++i) EXPECT_EQ(params[i], 0.5f) << "grid entry " << i << " moved";
  for (std::size_t i = n_grid; i < n; ++i)
    // First Adam step moves by lr in the direction of -(l2 * p): 0.5 - 0.01.
    EXPECT_NEAR(params[i], 0.49f, 1e-6f) << "MLP weight " << i;  // 1e-6: float rounding of lr

  // A grid entry with gradient moves the same with or without weight decay.
  std::vector<float> a(n, 0.5f), b(n, 0.5f);
  AdamOptions no_decay = options;
  no_decay.l2_reg = 0.0f;
  Adam with(layout, options), without(layout, no_decay);
  g.values[3] = 2.0f;
  with.step(a, g);
  without.step(b, g);
  EXPECT_EQ(a[3], b[3]);
  EXPECT_NEAR(a[3], 0.49f, 1e-6f);  // first step: -lr * sign(g); 1e-6: float rounding
}

TEST(Adam, UntouchedChunksAreSkipped) {
  const ParamLayout layout = tiny_layout();
  std::vector<float> params(static_cast<std::size_t>(layout.n_params()), 0.25f);
  Adam adam(layout, AdamOptions{});
  Gradients g;
  g.allocate(layout);
  g.values[0] = 1.0f;  // chunk 0 touched; chunk 1 holds a stale non-zero but is not touched
  g.values[std::size_t{1} << kGradChunkLog2] = 1.0f;
  g.chunk_touched[0] = 1;
  adam.step(params, g);
  EXPECT_NEAR(params[0], 0.24f, 1e-6f);  // 1e-6: float rounding of lr
  EXPECT_EQ(params[std::size_t{1} << kGradChunkLog2], 0.25f);
}

TEST(Adam, LearningRateScheduleAndCheck) {
  AdamOptions o;
  o.decay_start = 100;
  o.decay_interval = 50;
  o.decay_base = 0.5f;
  const Adam adam(tiny_layout(), o);
  EXPECT_FLOAT_EQ(adam.learning_rate_at(99), 1e-2f);
  EXPECT_FLOAT_EQ(adam.learning_rate_at(100), 1e-2f);
  EXPECT_FLOAT_EQ(adam.learning_rate_at(150), 5e-3f);
  EXPECT_FLOAT_EQ(adam.learning_rate_at(249), 2.5e-3f);
  AdamOptions bad;
  bad.beta2 = 1.0f;
  EXPECT_THROW(bad.check(), InputError);
  bad = AdamOptions{};
  bad.learning_rate = 0.0f;
  EXPECT_THROW(Adam(tiny_layout(), bad), InputError);
}

}  // namespace
}  // namespace adf::field
