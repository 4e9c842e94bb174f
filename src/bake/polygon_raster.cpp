#include "adf/bake/polygon_raster.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::bake {

int winding_number(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  int wn = 0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const double side = (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
    if (a.y() <= p.y()) {
      if (b.y() > p.y() && side > 0.0) ++wn;  // upward edge, p on its left
    } else if (b.y() <= p.y() && side < 0.0) {
      --wn;  // downward edge, p on its right
    }
  }
  return wn;
}

std::vector<float> rasterize_polygon(std::span<const Eigen::Vector2d> polygon, int width, int height,
                                     int supersampling) {
  ADF_CHECK(width > 0 && height > 0, "rasterising onto an empty grid");
  ADF_CHECK(supersampling >= 1 && supersampling <= 64, "supersampling must be in [1, 64]");
  std::vector<float> coverage(static_cast<std::size_t>(width) * height, 0.0f);
  const std::size_t n = polygon.size();
  if (n < 3) return coverage;
  double y_min = polygon[0].y(), y_max = polygon[0].y();
  for (const auto& p : polygon) y_min = std::min(y_min, p.y()), y_max = std::max(y_max, p.y());
  const int s = supersampling;
  const float inv_samples = 1.0f / static_cast<float>(s * s);
  const int row_begin = std::clamp(static_cast<int>(std::floor(y_min)), 0, height);
  const int row_end = std::clamp(static_cast<int>(std::floor(y_max)) + 1, 0, height);

  parallel_for_ranges(row_begin, row_end, 4, [&](std::int64_t y_begin, std::int64_t y_end) {
    // Per-chunk scratch, reused for every sample row.
    std::vector<std::pair<double, int>> crossings;  // (x, +1 upward / -1 downward edge)
    crossings.reserve(n);
    std::vector<int> counts(static_cast<std::size_t>(width));
    for (std::int64_t y = y_begin; y < y_end; ++y) {
      std::fill(counts.begin(), counts.end(), 0);
      for (int j = 0; j < s; ++j) {
        const double yc = static_cast<double>(y) + (j + 0.5) / s;
        crossings.clear();
        for (std::size_t i = 0; i < n; ++i) {
          const Eigen::Vector2d& a = polygon[i];
          const Eigen::Vector2d& b = polygon[(i + 1) % n];
          if ((a.y() <= yc) == (b.y() <= yc)) continue;  // the half-open rule of winding_number
          const double x = a.x() + (yc - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
          crossings.emplace_back(x, b.y() > a.y() ? 1 : -1);
        }
        std::sort(crossings.begin(), crossings.end());
        // Between crossings k and k+1 the winding number is -(sum of directions 0..k).
        int prefix = 0;
        for (std::size_t k = 0; k + 1 < crossings.size(); ++k) {
          prefix += crossings[k].second;
          if (prefix == 0) continue;
          // Sample columns m with x_k <= (m + 0.5) / s < x_{k+1}.
          const double lo = std::ceil(crossings[k].first * s - 0.5);
          const double hi = std::ceil(crossings[k + 1].first * s - 0.5);
          const auto m0 = static_cast<std::int64_t>(std::clamp(lo, 0.0, static_cast<double>(width) * s));
          const auto m1 = static_cast<std::int64_t>(std::clamp(hi, 0.0, static_cast<double>(width) * s));
          for (std::int64_t m = m0; m < m1; ++m) ++counts[static_cast<std::size_t>(m / s)];
        }
      }
      float* row = coverage.data() + static_cast<std::size_t>(y) * width;
      for (int x = 0; x < width; ++x) row[x] = static_cast<float>(counts[x]) * inv_samples;
    }
  });
  return coverage;
}

}  // namespace adf::bake
