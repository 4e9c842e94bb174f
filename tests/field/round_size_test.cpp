#include "adf/field/round_size.h"

#include <gtest/gtest.h>

#include <cmath>

namespace adf::field {
namespace {

constexpr float kTmin = 1e-4f;  // the renderers' early termination

TEST(RoundSize, EmptySpaceAsksForAFullRound) {
  EXPECT_EQ(next_round_samples(1.0f, 1.0f, 16, kTmin, 4, 32), 32);
  EXPECT_EQ(next_round_samples(0.5f, 0.5f, 16, kTmin, 4, 32), 32);  // nothing gained in the last round
}

TEST(RoundSize, ASharpSurfaceAsksForWhatIsLeftWithAMargin) {
  // 4 samples took T from 1 to 0.01: rate ln(100) / 4 per sample; ln(1e4) - ln(100) = ln(100)
  // is left, i.e. 4 more samples at that rate, 5 with the 25% margin.
  EXPECT_EQ(next_round_samples(1.0f, 0.01f, 4, kTmin, 4, 32), 5);
  // A soft surface: 16 samples took T from 1 to 0.5; far more than a round is left.
  EXPECT_EQ(next_round_samples(1.0f, 0.5f, 16, kTmin, 4, 32), 32);
}

TEST(RoundSize, StaysWithinItsBounds) {
  EXPECT_EQ(next_round_samples(1.0f, 2e-4f, 4, kTmin, 4, 32), 4);  // almost done: the minimum
  EXPECT_EQ(next_round_samples(1.0f, 0.0f, 4, kTmin, 4, 32), 4);   // opaque (the caller retires it)
  EXPECT_EQ(next_round_samples(1.0f, 0.9f, 0, kTmin, 4, 32), 32);  // no samples last round
}

}  // namespace
}  // namespace adf::field
