#include "adf/bake/polygon_raster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "adf/bake/bezier_shape.h"
#include "adf/core/random.h"

namespace adf::bake {
namespace {

std::vector<Eigen::Vector2d> rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

TEST(PolygonRaster, AxisAlignedRectanglesAreExact) {
  const auto full = rasterize_polygon(rectangle(2.0, 1.0, 6.0, 4.0), 8, 6, 4);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x)
      EXPECT_EQ(full[static_cast<std::size_t>(y) * 8 + x], (x >= 2 && x < 6 && y >= 1 && y < 4) ? 1.0f : 0.0f);
  // Edges through pixel middles: half the 4 x 4 sub-samples, a quarter at the corners.
  const auto half = rasterize_polygon(rectangle(2.5, 1.5, 5.5, 3.5), 8, 6, 4);
  EXPECT_EQ(half[1 * 8 + 2], 0.25f);
  EXPECT_EQ(half[1 * 8 + 3], 0.5f);
  EXPECT_EQ(half[2 * 8 + 3], 1.0f);
  EXPECT_EQ(half[2 * 8 + 5], 0.5f);
  EXPECT_EQ(half[3 * 8 + 5], 0.25f);
  // Orientation does not matter.
  auto reversed = rectangle(2.0, 1.0, 6.0, 4.0);
  std::swap(reversed[1], reversed[3]);
  EXPECT_EQ(rasterize_polygon(reversed, 8, 6, 4), full);
}

TEST(PolygonRaster, ScanlineMatchesTheWindingNumberReference) {
  Pcg32 rng(17);
  for (int trial = 0; trial < 4; ++trial) {
    const BezierShape shape = random_bezier_shape(rng, {20.3, 15.7}, 9.0 + trial);
    const std::vector<Eigen::Vector2d> polygon = shape.flatten(16);
    const int s = 3;
    const auto coverage = rasterize_polygon(polygon, 40, 32, s);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 40; ++x) {
        int inside = 0;
        for (int j = 0; j < s; ++j)
          for (int i = 0; i < s; ++i)
            inside += polygon_contains(polygon, {x + (i + 0.5) / s, y + (j + 0.5) / s});
        EXPECT_EQ(coverage[static_cast<std::size_t>(y) * 40 + x], static_cast<float>(inside) / (s * s))
            << "trial " << trial << " at " << x << "," << y;
      }
  }
}

TEST(PolygonRaster, AreaOfACircleAndTheNonZeroRule) {
  std::vector<Eigen::Vector2d> circle;
  for (int k = 0; k < 200; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 200;
    circle.emplace_back(30.0 + 12.0 * std::cos(a), 25.0 + 12.0 * std::sin(a));
  }
  const auto coverage = rasterize_polygon(circle, 60, 50, 8);
  double area = 0.0;
  for (float c : coverage) area += static_cast<double>(c);
  // 0.5 %: 8 x 8 supersampling of a radius-12 disc (the 200-gon's area differs by 0.02 %).
  EXPECT_NEAR(area, std::numbers::pi * 144.0, 0.005 * std::numbers::pi * 144.0);
  // A pentagram winds twice around its centre: inside under the non-zero rule.
  std::vector<Eigen::Vector2d> star;
  for (int k = 0; k < 5; ++k) {
    const double a = 2.0 * std::numbers::pi * (2 * k) / 5;
    star.emplace_back(10.0 + 8.0 * std::sin(a), 10.0 - 8.0 * std::cos(a));
  }
  EXPECT_EQ(std::abs(winding_number(star, {10.0, 10.0})), 2);
  EXPECT_EQ(rasterize_polygon(star, 20, 20, 2)[9 * 20 + 9], 1.0f);
}

}  // namespace
}  // namespace adf::bake
