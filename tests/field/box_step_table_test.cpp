#include "adf/field/box_step_table.h"

#include <gtest/gtest.h>

#include <random>

namespace adf::field {
namespace {

// Spacings that exercise every branch of the loop: the default (flat steps, then cone steps),
// a cone step clamped by dt_max, and a contracted_dt below dt_min.
std::vector<SampleSpacing> spacings() {
  SampleSpacing a;
  SampleSpacing b;
  b.dt_max = 0.01f;
  SampleSpacing c;
  c.contracted_dt = 0.5f * c.dt_min;
  c.cone_angle = 1.0f / 64.0f;
  return {a, b, c};
}

TEST(BoxStepTable, TablePointsAreTheLoopsSteps) {
  for (const SampleSpacing& s : spacings()) {
    const BoxStepTable lattice(0.05f, s);
    ASSERT_GT(lattice.size(), 100);
    float t = 0.05f;
    for (int k = 1; k < 200; ++k) {
      // One step of the loop from a table point lands on the next table point, bit for bit.
      const float next_stop = t + s.step(t, 1.0f);
      EXPECT_EQ(advance_box_lattice(t, std::nextafter(next_stop, 1e9f), s), next_stop) << k;
      t = next_stop;
    }
  }
}

TEST(BoxStepTable, AdvanceEqualsTheLoopBitForBit) {
  std::mt19937 rng(5);
  for (const SampleSpacing& s : spacings()) {
    const float t0 = 0.05f;
    const BoxStepTable lattice(t0, s, 16.0f);
    // Every table point as a start, stops anywhere up to the table's end (and on points).
    std::vector<float> points;
    {
      float t = t0;
      while (t < 15.0f) points.push_back(t), t += s.step(t, 1.0f);
    }
    std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
    std::uniform_real_distribution<float> u(0.0f, 16.0f);
    int used = 0;
    for (int r = 0; r < 20000; ++r) {
      const float t = points[pick(rng)];
      const float t_stop = r % 3 == 0 ? points[pick(rng)] : u(rng);
      float fast = -1.0f;
      if (lattice.advance(t, t_stop, s, fast)) {
        ++used;
        ASSERT_EQ(fast, advance_box_lattice(t, t_stop, s)) << "t " << t << " t_stop " << t_stop;
      }
    }
    EXPECT_GT(used, 15000);  // the table answers almost everything inside its range
  }
}

TEST(BoxStepTable, DeclinesWhatItCannotAnswerExactly) {
  const SampleSpacing s;
  const BoxStepTable lattice(0.05f, s, 2.0f);
  float out = 0.0f;
  const float t1 = 0.05f + s.step(0.05f, 1.0f);
  EXPECT_TRUE(lattice.advance(t1, 1.0f, s, out));
  EXPECT_FALSE(lattice.advance(std::nextafter(t1, 1.0f), 1.0f, s, out));  // not a table point
  EXPECT_FALSE(lattice.advance(t1, 5.0f, s, out));                         // past the table
  SampleSpacing coarse = s;
  coarse.dt_min *= 8.0f, coarse.contracted_dt *= 8.0f, coarse.cone_angle *= 8.0f;
  EXPECT_FALSE(lattice.advance(t1, 1.0f, coarse, out));  // another spacing's lattice
}

}  // namespace
}  // namespace adf::field
