#include "adf/field/fast_exp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>

namespace adf::field {
namespace {

// Relative error against double precision over a dense sweep of a in [0, 87] (the clamp), denser near 0
// where 1 - exp(-a) is small. Measured worst: 8.5e-8 and 1.4e-7; 3e-7 (2.5 float epsilons) leaves
// room for another compiler's contraction of the polynomial into FMAs, not for a wrong term.
TEST(FastExp, ExpNegAndOneMinusExpNegAreWithinTheStatedRelativeError) {
  constexpr double kRelTol = 3e-7;
  double worst_exp = 0.0, worst_alpha = 0.0;
  for (int i = 0; i <= 400000; ++i) {
    const double u = i / 400000.0;
    for (const double a : {u * u * 87.0, u * 1e-3, u * 1e-7}) {
      const auto af = static_cast<float>(a);
      const double ad = af;  // the argument the float functions see
      const double exp_ref = std::exp(-ad);
      const double alpha_ref = -std::expm1(-ad);
      const double exp_fast = exp_neg(af), alpha_fast = one_minus_exp_neg(af);
      worst_exp = std::fmax(worst_exp, std::fabs(exp_fast - exp_ref) / exp_ref);
      if (alpha_ref > 0.0) worst_alpha = std::fmax(worst_alpha, std::fabs(alpha_fast - alpha_ref) / alpha_ref);
    }
  }
  EXPECT_LT(worst_exp, kRelTol);
  EXPECT_LT(worst_alpha, kRelTol);
}

// The field's densities and colours (radiance_field.cpp): exp over the whole clamp range, positive
// arguments included, and the sigmoid; same tolerance and reason as above.
TEST(FastExp, ExpClampedAndSigmoidAreWithinTheStatedRelativeError) {
  constexpr double kRelTol = 3e-7;
  double worst_exp = 0.0, worst_sigmoid = 0.0;
  for (int i = 0; i <= 400000; ++i) {
    const auto x = static_cast<float>(-87.0 + 175.0 * i / 400000.0);
    const double xd = x;
    const double exp_ref = std::exp(xd), sigmoid_ref = 1.0 / (1.0 + std::exp(-xd));
    worst_exp = std::fmax(worst_exp, std::fabs(static_cast<double>(exp_clamped(x)) - exp_ref) / exp_ref);
    worst_sigmoid = std::fmax(worst_sigmoid, std::fabs(static_cast<double>(sigmoid_fast(x)) - sigmoid_ref) / sigmoid_ref);
  }
  EXPECT_LT(worst_exp, kRelTol);
  EXPECT_LT(worst_sigmoid, kRelTol);
  // Clamped, never inf or 0: exp(1e4) = exp(88) < FLT_MAX, exp(-1e4) = exp(-87) > 0.
  EXPECT_TRUE(std::isfinite(exp_clamped(1e4f)));
  EXPECT_GT(exp_clamped(1e4f), 1e38f);
  EXPECT_GT(exp_clamped(-1e4f), 0.0f);
  EXPECT_EQ(sigmoid_fast(1e4f), 1.0f);
  EXPECT_EQ(sigmoid_fast(0.0f), 0.5f);
}

TEST(FastExp, EdgeValues) {
  EXPECT_EQ(exp_neg(0.0f), 1.0f);
  EXPECT_EQ(one_minus_exp_neg(0.0f), 0.0f);
  // Beyond the clamp exp(-a) stays at exp(-87) (tiny, positive) and 1 - exp(-a) at 1.
  EXPECT_GT(exp_neg(1e4f), 0.0f);
  EXPECT_LT(exp_neg(1e4f), 1e-37f);
  EXPECT_EQ(one_minus_exp_neg(1e4f), 1.0f);
  EXPECT_EQ(one_minus_exp_neg(INFINITY), 1.0f);
}

}  // namespace
}  // namespace adf::field
