#include "adf/field/mlp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "adf/field/simd.h"

namespace adf::field {
namespace {

std::vector<float> random_vector(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

std::size_t at(int row, int s) { return static_cast<std::size_t>(row) * kBlockSize + static_cast<std::size_t>(s); }

struct Shape {
  int rows, cols;
};

// Odd shapes exercise the register-tile remainders (rows not a multiple of 4, cols of 4).
const Shape kShapes[] = {{64, 32}, {16, 64}, {3, 64}, {64, 64}, {5, 7}, {1, 1}, {13, 30}};

TEST(Mlp, ForwardMatchesNaiveProduct) {
  for (const Shape sh : kShapes) {
    const auto w = random_vector(static_cast<std::size_t>(sh.rows * sh.cols), 1);
    const auto in = random_vector(static_cast<std::size_t>(sh.cols) * kBlockSize, 2);
    std::vector<float> out(static_cast<std::size_t>(sh.rows) * kBlockSize), out_relu(out.size());
    mlp_layer_forward(w.data(), sh.rows, sh.cols, in.data(), out.data(), Activation::none);
    mlp_layer_forward(w.data(), sh.rows, sh.cols, in.data(), out_relu.data(), Activation::relu);
    for (int r = 0; r < sh.rows; ++r)
      for (int s = 0; s < kBlockSize; ++s) {
        double ref = 0.0;
        for (int k = 0; k < sh.cols; ++k) ref += static_cast<double>(w[static_cast<std::size_t>(r * sh.cols + k)]) * static_cast<double>(in[at(k, s)]);
        // 1e-5 * cols: float32 dot product of up to 64 terms of magnitude <= 1.
        EXPECT_NEAR(out[at(r, s)], ref, 1e-5 * sh.cols);
        EXPECT_NEAR(out_relu[at(r, s)], std::max(ref, 0.0), 1e-5 * sh.cols);
      }
  }
}

TEST(Mlp, BackwardInputIsTransposedProductWithReluMask) {
  for (const Shape sh : kShapes) {
    const auto w = random_vector(static_cast<std::size_t>(sh.rows * sh.cols), 3);
    const auto dout = random_vector(static_cast<std::size_t>(sh.rows) * kBlockSize, 4);
    const auto relu_out = random_vector(static_cast<std::size_t>(sh.cols) * kBlockSize, 5);
    const int din_rows = std::max(1, sh.cols - 2);  // a prefix of the inputs, as the colour MLP needs
    std::vector<float> din(static_cast<std::size_t>(din_rows) * kBlockSize), din_masked(din.size());
    mlp_layer_backward_input(w.data(), sh.rows, sh.cols, din_rows, dout.data(), nullptr, din.data());
    mlp_layer_backward_input(w.data(), sh.rows, sh.cols, din_rows, dout.data(), relu_out.data(), din_masked.data());
    for (int k = 0; k < din_rows; ++k)
      for (int s = 0; s < kBlockSize; ++s) {
        double ref = 0.0;
        for (int r = 0; r < sh.rows; ++r) ref += static_cast<double>(w[static_cast<std::size_t>(r * sh.cols + k)]) * static_cast<double>(dout[at(r, s)]);
        EXPECT_NEAR(din[at(k, s)], ref, 1e-5 * sh.rows);  // 1e-5 * rows: float32 dot product
        EXPECT_NEAR(din_masked[at(k, s)], relu_out[at(k, s)] > 0.0f ? ref : 0.0, 1e-5 * sh.rows);
      }
  }
}

TEST(Mlp, WeightGradientAccumulatesLanePartials) {
  for (const Shape sh : kShapes) {
    const auto dout = random_vector(static_cast<std::size_t>(sh.rows) * kBlockSize, 6);
    const auto in = random_vector(static_cast<std::size_t>(sh.cols) * kBlockSize, 7);
    const std::size_t n_w = static_cast<std::size_t>(sh.rows * sh.cols);
    std::vector<float> lanes(n_w * kLanes, 0.0f);
    lanes[0] = 0.5f;  // accumulation adds to what is there
    mlp_layer_accumulate_weight_gradient(dout.data(), sh.rows, in.data(), sh.cols, lanes.data());
    mlp_layer_accumulate_weight_gradient(dout.data(), sh.rows, in.data(), sh.cols, lanes.data());
    for (int r = 0; r < sh.rows; ++r)
      for (int k = 0; k < sh.cols; ++k) {
        double ref = 0.0;
        for (int s = 0; s < kBlockSize; ++s) ref += 2.0 * static_cast<double>(dout[at(r, s)]) * static_cast<double>(in[at(k, s)]);
        const std::size_t w = static_cast<std::size_t>(r * sh.cols + k);
        double got = w == 0 ? -0.5 : 0.0;
        for (int j = 0; j < kLanes; ++j) got += static_cast<double>(lanes[w * kLanes + static_cast<std::size_t>(j)]);
        EXPECT_NEAR(got, ref, 1e-4 * kBlockSize / 16);  // float32 sums of 2 x 128 products <= 1
      }
  }
}

}  // namespace
}  // namespace adf::field
