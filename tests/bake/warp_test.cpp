#include "adf/bake/warp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "adf/core/random.h"

namespace adf::bake {
namespace {

TEST(Warp, IntegerFlowShiftsExactly) {
  ImageF image_j(9, 7, 2);
  Pcg32 rng(1);
  for (float& v : image_j.data) v = rng.next_float();
  FlowField flow(9, 7, false);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) flow.set(x, y, 2.0f, -1.0f);
  const WarpResult out = warp_bilinear(image_j, flow);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) {
      const bool inside = x + 2 < 9 && y - 1 >= 0;
      EXPECT_EQ(out.valid[static_cast<std::size_t>(y) * 9 + x] != 0, inside) << x << "," << y;
      for (int c = 0; c < 2; ++c) EXPECT_EQ(out.image.at(x, y, c), inside ? image_j.at(x + 2, y - 1, c) : 0.0f);
    }
}

TEST(Warp, BilinearReproducesALinearRamp) {
  ImageF image_j(20, 15, 1);
  for (int y = 0; y < 15; ++y)
    for (int x = 0; x < 20; ++x) image_j.at(x, y) = 0.1f * static_cast<float>(x) - 0.05f * static_cast<float>(y) + 1.0f;
  FlowField flow(12, 10, false);  // frame i may differ in size from image j
  Pcg32 rng(2);
  for (float& v : flow.uv) v = 3.0f * rng.next_float();
  const WarpResult out = warp_bilinear(image_j, flow);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 12; ++x) {
      ASSERT_TRUE(out.valid[static_cast<std::size_t>(y) * 12 + x]);
      const double sx = x + static_cast<double>(flow.u(x, y)), sy = y + static_cast<double>(flow.v(x, y));
      EXPECT_NEAR(out.image.at(x, y), 0.1 * sx - 0.05 * sy + 1.0, 1e-5);  // 1e-5: float32 arithmetic
    }
}

TEST(Warp, HalfPixelBorderAndNonFiniteFlow) {
  ImageF image_j(4, 3, 1);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 3; ++y) image_j.at(x, y) = static_cast<float>(10 * y + x);
  FlowField flow(4, 1, false);
  flow.set(0, 0, 3.25f, 0.0f);   // lands at x = 3.75, inside [0, 4): the last column, clamped
  flow.set(1, 0, 3.01f, 0.0f);   // lands at x = 4.51: outside
  flow.set(2, 0, -2.51f, 0.0f);  // lands at x = -0.01: outside
  flow.set(3, 0, std::numeric_limits<float>::quiet_NaN(), 0.0f);
  const WarpResult out = warp_bilinear(image_j, flow);
  EXPECT_EQ(out.valid[0], 1);
  EXPECT_FLOAT_EQ(out.image.at(0, 0), 3.0f);
  EXPECT_EQ(out.valid[1], 0);
  EXPECT_EQ(out.valid[2], 0);
  EXPECT_EQ(out.valid[3], 0);
  EXPECT_EQ(out.image.at(3, 0), 0.0f);
}

}  // namespace
}  // namespace adf::bake
