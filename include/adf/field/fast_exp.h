#pragma once
// exp(-a) and 1 - exp(-a) of a sample's optical thickness a >= 0, as branch-free float
// arithmetic that compilers vectorise: the renderers turn every sample's density into an opacity
// and a transmittance factor, and libm's scalar expf/expm1f calls for that cost ~6% of a render
// (perf, adf bake at 640x480, with them in place of these).
//
// exp: Cody-Waite reduction x = n ln2 + r, |r| <= ln2 / 2, and Cephes' degree-7 expf polynomial;
// 1 - exp(-a) (= -expm1(-a)) uses its Taylor series below 0.35, where 1 - exp(-a) would cancel,
// and 1 - exp(-a) above. Relative errors against double precision, measured over a in [0, 87]
// (tests/field/fast_exp_test.cpp): 8.5e-8 for exp(-a), 1.4e-7 for 1 - exp(-a) (float epsilon is
// 1.19e-7). Beyond a = 87 the results are those of 87 (exp(-87) = 1.6e-38), far under any
// threshold that matters. exp_clamped is the same computation for any x (relative error
// measured over [-87, 88]: see the test).
#include <algorithm>
#include <bit>
#include <cstdint>

namespace adf::field {

// exp(x) with x clamped to [-87, 88] (exp(88) = 1.65e38, under FLT_MAX; exp(-87) = 1.6e-38):
// the field's densities (exp of its log-density output) and sigmoid colours use it too, so that
// every path that evaluates the network (training and rendering) vectorises them alike.
inline float exp_clamped(float x) {
  x = std::min(std::max(x, -87.0f), 88.0f);
  // n = x / ln2 rounded to the nearest integer: adding and subtracting 1.5 * 2^23 rounds a float
  // of magnitude < 2^22 (std::nearbyint and std::floor would keep GCC from vectorising).
  const float n = (x * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
  const float r = (x - n * 0.693359375f) - n * -2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float e = p * r * r + r + 1.0f;
  const float scale = std::bit_cast<float>(static_cast<std::int32_t>(n + 127.0f) << 23);
  return e * scale;
}

// exp(-a) for a >= 0.
inline float exp_neg(float a) { return exp_clamped(-a); }

// 1 / (1 + exp(-x)).
inline float sigmoid_fast(float x) { return 1.0f / (1.0f + exp_clamped(-x)); }

// 1 - exp(-a) for a >= 0, without cancellation for small a.
inline float one_minus_exp_neg(float a) {
  // Taylor series of 1 - exp(-a) to a^7: the first term left out, a^8 / 8!, is below 6e-9 a
  // relative for a < 0.35.
  float t = a * (1.0f / 5040.0f);
  t = a * (1.0f / 720.0f - t);
  t = a * (1.0f / 120.0f - t);
  t = a * (1.0f / 24.0f - t);
  t = a * (1.0f / 6.0f - t);
  t = a * (0.5f - t);
  t = a * (1.0f - t);
  return a < 0.35f ? t : 1.0f - exp_neg(a);
}

}  // namespace adf::field
