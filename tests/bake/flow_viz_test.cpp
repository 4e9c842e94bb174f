#include "adf/bake/flow_viz.h"

#include <gtest/gtest.h>

#include <cmath>

#include "adf/core/error.h"

namespace adf::bake {
namespace {

TEST(FlowViz, ColourWheelHasTheMiddleburyHues) {
  const auto& wheel = flow_color_wheel();
  ASSERT_EQ(wheel.size(), 55u);
  EXPECT_EQ(wheel[0], (Rgb8{255, 0, 0}));      // red, start of RY (15)
  EXPECT_EQ(wheel[14], (Rgb8{255, 238, 0}));   // floor(255 * 14 / 15) = 238
  EXPECT_EQ(wheel[15], (Rgb8{255, 255, 0}));   // yellow, start of YG (6)
  EXPECT_EQ(wheel[21], (Rgb8{0, 255, 0}));     // green, start of GC (4)
  EXPECT_EQ(wheel[25], (Rgb8{0, 255, 255}));   // cyan, start of CB (11)
  EXPECT_EQ(wheel[36], (Rgb8{0, 0, 255}));     // blue, start of BM (13)
  EXPECT_EQ(wheel[49], (Rgb8{255, 0, 255}));   // magenta, start of MR (6)
  EXPECT_EQ(wheel[54], (Rgb8{255, 0, 43}));    // 255 - floor(255 * 5 / 6)
}

TEST(FlowViz, ColoursFollowAngleAndMagnitude) {
  EXPECT_EQ(flow_uv_to_rgb(0.0, 0.0), (Rgb8{255, 255, 255}));  // no motion is white
  // u = -1: atan2(0, 1) = 0 -> fk = 27, wheel[27] = (0, 255 - floor(510 / 11), 255) = (0, 209, 255).
  const Rgb8 left = flow_uv_to_rgb(-1.0, 0.0);
  EXPECT_EQ(left[0], 0);
  EXPECT_NEAR(left[1], 209, 1);  // 1: floor(255 * (209 / 255)) may land one below in double
  EXPECT_EQ(left[2], 255);
  // Half magnitude: 1 - 0.5 * (1 - colour).
  const Rgb8 half = flow_uv_to_rgb(-0.5, 0.0);
  EXPECT_EQ(half[0], 127);  // floor(255 * 0.5)
  EXPECT_EQ(half[2], 255);
  // Beyond the unit circle: darkened to 75 %.
  const Rgb8 far = flow_uv_to_rgb(-2.0, 0.0);
  EXPECT_EQ(far[0], 0);
  EXPECT_NEAR(far[1], 156, 1);  // floor(255 * 209 / 255 * 0.75) = 156
  EXPECT_EQ(far[2], 191);       // floor(255 * 0.75)
  // Rightward motion is red-ish (the end of the wheel, MR).
  const Rgb8 right = flow_uv_to_rgb(1.0, 0.0);
  EXPECT_EQ(right[0], 255);
  EXPECT_EQ(right[1], 0);
}

TEST(FlowViz, NormalisesByTheLargestValidFlow) {
  FlowField flow(3, 1, true);
  flow.set(0, 0, -10.0f, 0.0f);
  flow.set(1, 0, -5.0f, 0.0f);
  flow.set(2, 0, -1000.0f, 0.0f);
  flow.valid[2] = 0;  // ignored for the normalisation
  const Image8 image = flow_to_rgb(flow);
  EXPECT_EQ(image.pixel(0, 0)[0], flow_uv_to_rgb(-10.0 / (10.0 + 1e-5), 0.0)[0]);
  EXPECT_EQ(image.pixel(1, 0)[0], 127);  // half the maximum magnitude
  FlowVizOptions fixed;
  fixed.max_flow_px = 20.0f;
  EXPECT_EQ(flow_to_rgb(flow, fixed).pixel(0, 0)[0], 127);
  fixed.max_flow_px = -1.0f;
  EXPECT_THROW(flow_to_rgb(flow, fixed), InputError);
}

TEST(FlowViz, SideBySideTintsInvalidPixels) {
  FlowField flow(2, 2, true);
  flow.set(0, 0, 1.0f, 2.0f);
  flow.valid[3] = 0;
  const Image8 colours = flow_to_rgb(flow);
  const Image8 both = flow_validity_side_by_side(flow);
  ASSERT_EQ(both.width, 4);
  ASSERT_EQ(both.height, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(both.pixel(x, y)[c], colours.pixel(x, y)[c]);
        const int valid_value = colours.pixel(x, y)[c];
        const int expected = flow.is_valid(x, y)
                                 ? valid_value
                                 : static_cast<int>(std::lround(0.35f * static_cast<float>(valid_value) + (c == 0 ? 0.65f * 255.0f : 0.0f)));
        EXPECT_EQ(both.pixel(2 + x, y)[c], expected);
      }
  Image8 frame(2, 2);
  for (auto& v : frame.rgb) v = 100;
  const Image8 over = flow_validity_side_by_side(flow, {}, &frame);
  EXPECT_EQ(over.pixel(2, 0)[1], 100);
  EXPECT_EQ(over.pixel(3, 1)[0], 201);  // 0.35 * 100 + 0.65 * 255 = 200.75
  EXPECT_EQ(over.pixel(3, 1)[1], 35);
}

}  // namespace
}  // namespace adf::bake
