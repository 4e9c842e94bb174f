#pragma once
// Anti-aliased coverage of a polygon (non-zero winding rule) on a pixel grid.
//
// Pixel (x, y) covers [x, x+1) x [y, y+1); coverage is the fraction of its S x S sub-sample
// points (x + (i + 0.5) / S, y + (j + 0.5) / S) inside the polygon. The fast path walks sample
// rows (scanline crossings of the polygon's edges); `polygon_contains` is the plain
// winding-number reference it is tested against.
#include <Eigen/Core>
#include <span>
#include <vector>

namespace adf::bake {

// Winding number of the closed polygon around point p (0 = outside).
int winding_number(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p);
inline bool polygon_contains(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  return winding_number(polygon, p) != 0;
}

// Coverage in [0, 1] per pixel of a width x height grid, row-major; S = supersampling >= 1.
std::vector<float> rasterize_polygon(std::span<const Eigen::Vector2d> polygon, int width, int height,
                                     int supersampling);

}  // namespace adf::bake
