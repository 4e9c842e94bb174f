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

TEST(RoundSize, TheLastSampleRateFollowsARisingDensity) {
  // 16 samples: 12 empty, then the surface took T to 0.1. The mean rate ln(10) / 16 asks for
  // 1.25 * 3 * 16 = 60 -> the maximum; the last sample alone (optical depth 1: rate 1 per
  // sample) asks for ceil(1.25 * (ln(1e4) - ln(10))) = ceil(8.63) = 9.
  const float T = 0.1f;
  EXPECT_EQ(next_round_samples(1.0f, T, 16, kTmin, 4, 32), 32);
  EXPECT_EQ(next_round_samples_from_last(1.0f, T, 16, 1.0f, kTmin, 4, 32), 9);
  // A (nearly) empty last sample keeps the round's mean rate.
  EXPECT_EQ(next_round_samples_from_last(1.0f, 0.01f, 4, 1e-4f, kTmin, 4, 32),
            next_round_samples(1.0f, 0.01f, 4, kTmin, 4, 32));
}

}  // namespace
}  // namespace adf::field
