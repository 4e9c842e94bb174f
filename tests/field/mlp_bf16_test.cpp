#include "adf/field/mlp_bf16.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace adf::field {
namespace {

std::vector<float> random_vector(std::size_t n, std::uint32_t seed, float lo = -1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, 1.0f);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

std::size_t at(int row, int s) { return static_cast<std::size_t>(row) * kBlockSize + static_cast<std::size_t>(s); }
double bf(float x) { return float_from_bf16(bf16_from_float(x)); }

TEST(Bf16, RoundsToNearestEven) {
  EXPECT_EQ(bf16_from_float(1.0f), 0x3f80u);
  EXPECT_EQ(bf16_from_float(-2.0f), 0xc000u);
  EXPECT_EQ(bf16_from_float(std::bit_cast<float>(0x3f808000u)), 0x3f80u);  // tie, even stays
  EXPECT_EQ(bf16_from_float(std::bit_cast<float>(0x3f818000u)), 0x3f82u);  // tie, odd rounds up
  EXPECT_EQ(bf16_from_float(std::bit_cast<float>(0x3f808001u)), 0x3f81u);  // above the tie
  EXPECT_EQ(bf16_from_float(std::bit_cast<float>(0x3f807fffu)), 0x3f80u);  // below the tie
  EXPECT_EQ(bf16_from_float(std::numeric_limits<float>::infinity()), 0x7f80u);
  EXPECT_EQ(bf16_from_float(std::numeric_limits<float>::max()), 0x7f80u);  // rounds past the largest bf16
  EXPECT_TRUE(std::isnan(float_from_bf16(bf16_from_float(std::numeric_limits<float>::quiet_NaN()))));
  // A NaN whose payload sits in the low 16 bits only stays a NaN (not infinity).
  EXPECT_TRUE(std::isnan(float_from_bf16(bf16_from_float(std::bit_cast<float>(0x7f800001u)))));
  for (std::uint32_t h = 0; h < 0x10000u; ++h) {  // every non-NaN bf16 converts back exactly
    const float x = float_from_bf16(static_cast<std::uint16_t>(h));
    if (std::isnan(x)) continue;
    ASSERT_EQ(bf16_from_float(x), h) << h;
  }
}

TEST(Bf16, PacksInputPairsLowThenHigh) {
  const std::vector<float> w = {1.0f, 2.0f, 3.0f, -1.0f, -2.0f, -3.0f};  // 2 rows x 3 cols
  const Bf16Matrix m = pack_bf16_matrix(w.data(), 2, 3);
  ASSERT_EQ(m.n_pairs(), 2);
  ASSERT_EQ(m.pairs.size(), 4u);
  EXPECT_EQ(m.pairs[0], 0x3f80u | (0x4000u << 16));  // w[0][0], w[0][1]
  EXPECT_EQ(m.pairs[1], 0x4040u);                     // w[0][2], zero past the odd fan-in
  EXPECT_EQ(m.pairs[2], 0xbf80u | (0xc000u << 16));
  EXPECT_EQ(m.pairs[3], 0xc040u);
}

struct Shape {
  int rows, cols;
};
// The field's layers (64x32, 64x64, 16x64, 3x64) and odd ones for the tile remainders.
const Shape kShapes[] = {{64, 32}, {16, 64}, {3, 64}, {64, 64}, {5, 7}, {1, 1}, {13, 30}};

TEST(Bf16, LayerIsTheProductOfTheRoundedFactors) {
  if (!bf16_layers_supported()) GTEST_SKIP() << "this build has no AVX512-BF16 kernel";
  for (const Shape sh : kShapes) {
    SCOPED_TRACE(std::to_string(sh.rows) + "x" + std::to_string(sh.cols));
    const auto w = random_vector(static_cast<std::size_t>(sh.rows * sh.cols), 1);
    const auto in = random_vector(static_cast<std::size_t>(sh.cols) * kBlockSize, 2);
    const Bf16Matrix m = pack_bf16_matrix(w.data(), sh.rows, sh.cols);
    std::vector<float> out(static_cast<std::size_t>(sh.rows) * kBlockSize), out_relu(out.size());
    mlp_layer_forward_bf16(m, in.data(), out.data(), Activation::none);
    mlp_layer_forward_bf16(m, in.data(), out_relu.data(), Activation::relu);
    for (int r = 0; r < sh.rows; ++r)
      for (int s = 0; s < kBlockSize; ++s) {
        double ref = 0.0;
        for (int k = 0; k < sh.cols; ++k) ref += bf(w[static_cast<std::size_t>(r * sh.cols + k)]) * bf(in[at(k, s)]);
        // Products of two bf16 are exact in fp32; 1e-6 * cols: the fp32 sum of <= 64 terms <= 1.
        ASSERT_NEAR(out[at(r, s)], ref, 1e-6 * sh.cols) << r << " " << s;
        ASSERT_NEAR(out_relu[at(r, s)], std::max(ref, 0.0), 1e-6 * sh.cols);
      }
  }
}

TEST(Bf16, LayerIsWithinBf16RoundingOfTheFp32Layer) {
  if (!bf16_layers_supported()) GTEST_SKIP() << "this build has no AVX512-BF16 kernel";
  for (const Shape sh : kShapes) {
    const auto w = random_vector(static_cast<std::size_t>(sh.rows * sh.cols), 3);
    const auto in = random_vector(static_cast<std::size_t>(sh.cols) * kBlockSize, 4, 0.0f);  // post-ReLU: >= 0
    const Bf16Matrix m = pack_bf16_matrix(w.data(), sh.rows, sh.cols);
    std::vector<float> out(static_cast<std::size_t>(sh.rows) * kBlockSize), ref(out.size());
    mlp_layer_forward_bf16(m, in.data(), out.data(), Activation::none);
    mlp_layer_forward(w.data(), sh.rows, sh.cols, in.data(), ref.data(), Activation::none);
    for (int r = 0; r < sh.rows; ++r)
      for (int s = 0; s < kBlockSize; ++s) {
        double abs_sum = 0.0;
        for (int k = 0; k < sh.cols; ++k) abs_sum += std::abs(double{w[static_cast<std::size_t>(r * sh.cols + k)]} * double{in[at(k, s)]});
        // Each factor is off by <= 2^-8 of itself (half an ulp of an 8-bit significand), so each
        // product by <= 2^-7 + 2^-16, the sum by that times sum |w x|; + 1e-6 * cols for the two
        // fp32 sums.
        ASSERT_LE(std::abs(double{out[at(r, s)]} - double{ref[at(r, s)]}), (0x1p-7 + 0x1p-16) * abs_sum + 1e-6 * sh.cols);
      }
  }
}

TEST(Bf16, PacksTheTransposeAlongTheOutputRows) {
  const std::vector<float> w = {1.0f, 2.0f, 3.0f, -1.0f, -2.0f, -3.0f, 0.5f, 0.25f, 4.0f};  // 3 rows x 3 cols
  const Bf16Matrix t = pack_bf16_transposed(w.data(), 3, 3);
  ASSERT_EQ(t.rows, 3);
  ASSERT_EQ(t.cols, 3);
  ASSERT_EQ(t.pairs.size(), 6u);
  EXPECT_EQ(t.pairs[0], 0x3f80u | (0xbf80u << 16));  // column 0: w[0][0], w[1][0]
  EXPECT_EQ(t.pairs[1], 0x3f00u);                     // w[2][0], zero past the odd row count
  EXPECT_EQ(t.pairs[4], 0x4040u | (0xc040u << 16));  // column 2: w[0][2], w[1][2]
  EXPECT_EQ(t.pairs[5], 0x4080u);
}

// The training kernels against the products of the rounded factors, exactly as the forward's
// test: both factors rounded to bf16, products exact in fp32, fp32 sums.
TEST(Bf16, BackwardInputIsTheProductOfTheRoundedFactors) {
  if (!bf16_layers_supported()) GTEST_SKIP() << "this build has no AVX512-BF16 kernel";
  for (const Shape sh : kShapes) {
    for (const bool relu : {false, true}) {
      SCOPED_TRACE(std::to_string(sh.rows) + "x" + std::to_string(sh.cols) + (relu ? " relu" : ""));
      const auto w = random_vector(static_cast<std::size_t>(sh.rows * sh.cols), 5);
      const auto dout = random_vector(static_cast<std::size_t>(sh.rows) * kBlockSize, 6);
      const auto relu_out = random_vector(static_cast<std::size_t>(sh.cols) * kBlockSize, 7);  // ~half <= 0
      const Bf16Matrix wt = pack_bf16_transposed(w.data(), sh.rows, sh.cols);
      const int din_rows = sh.cols > 2 ? sh.cols - 1 : sh.cols;  // a layer's first rows only, as the colour MLP's
      std::vector<float> din(static_cast<std::size_t>(sh.cols) * kBlockSize, -7.0f);
      mlp_layer_backward_input_bf16(wt, din_rows, dout.data(), relu ? relu_out.data() : nullptr, din.data());
      for (int k = 0; k < sh.cols; ++k)
        for (int s = 0; s < kBlockSize; ++s) {
          if (k >= din_rows) {
            ASSERT_EQ(din[at(k, s)], -7.0f) << "row past din_rows written";
            continue;
          }
          double ref = 0.0;
          for (int r = 0; r < sh.rows; ++r) ref += bf(w[static_cast<std::size_t>(r * sh.cols + k)]) * bf(dout[at(r, s)]);
          if (relu && !(relu_out[at(k, s)] > 0.0f)) ref = 0.0;
          ASSERT_NEAR(din[at(k, s)], ref, 1e-6 * sh.rows) << k << " " << s;  // fp32 sums of <= 64 terms <= 1
        }
    }
  }
}

TEST(Bf16, WeightGradientLanesSumNeighbouringSamplePairs) {
  if (!bf16_layers_supported()) GTEST_SKIP() << "this build has no AVX512-BF16 kernel";
  for (const Shape sh : kShapes) {
    SCOPED_TRACE(std::to_string(sh.rows) + "x" + std::to_string(sh.cols));
    const auto dout = random_vector(static_cast<std::size_t>(sh.rows) * kBlockSize, 8);
    const auto in = random_vector(static_cast<std::size_t>(sh.cols) * kBlockSize, 9, 0.0f);
    constexpr int kLanes16 = 16;
    std::vector<float> lanes(static_cast<std::size_t>(sh.rows * sh.cols) * kLanes16, 0.0f);
    // Called twice: the kernel accumulates.
    mlp_layer_accumulate_weight_gradient_bf16(dout.data(), sh.rows, in.data(), sh.cols, lanes.data());
    mlp_layer_accumulate_weight_gradient_bf16(dout.data(), sh.rows, in.data(), sh.cols, lanes.data());
    for (int r = 0; r < sh.rows; ++r)
      for (int k = 0; k < sh.cols; ++k)
        for (int j = 0; j < kLanes16; ++j) {
          double ref = 0.0;
          for (int s = 0; s < kBlockSize; ++s)
            if (s % 32 / 2 == j) ref += bf(dout[at(r, s)]) * bf(in[at(k, s)]);
          // kBlockSize / 16 terms of <= 1 summed in fp32, twice.
          ASSERT_NEAR(lanes[static_cast<std::size_t>((r * sh.cols + k) * kLanes16 + j)], 2.0 * ref, 1e-6 * kBlockSize)
              << r << " " << k << " lane " << j;
        }
  }
}

}  // namespace
}  // namespace adf::field
