#include "adf/bake/warp.h"

#include <algorithm>
#include <cmath>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::bake {

WarpResult warp_bilinear(const ImageF& image_j, const FlowField& flow) {
  ADF_CHECK(image_j.width > 0 && image_j.height > 0 && image_j.channels > 0, "warping an empty image");
  ADF_CHECK(flow.uv.size() == flow.num_pixels() * 2, "flow uv size");
  const int wj = image_j.width, hj = image_j.height, nc = image_j.channels;
  WarpResult out;
  out.image = ImageF(flow.width, flow.height, nc);
  out.valid.assign(flow.num_pixels(), 0);
  parallel_for(0, flow.height, 8, [&](std::int64_t y) {
    for (int x = 0; x < flow.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * flow.width + x;
      // Continuous point in frame j, and its index coordinates (pixel centres at k + 0.5).
      const double px = x + 0.5 + static_cast<double>(flow.uv[2 * i]);
      const double py = static_cast<double>(y) + 0.5 + static_cast<double>(flow.uv[2 * i + 1]);
      if (!(px >= 0.0 && px < wj && py >= 0.0 && py < hj)) continue;  // also rejects NaN
      const double sx = px - 0.5, sy = py - 0.5;
      const double fx0 = std::floor(sx), fy0 = std::floor(sy);
      const double ax = sx - fx0, ay = sy - fy0;
      const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
      const int xa = std::clamp(x0, 0, wj - 1), xb = std::clamp(x0 + 1, 0, wj - 1);
      const int ya = std::clamp(y0, 0, hj - 1), yb = std::clamp(y0 + 1, 0, hj - 1);
      const float* p00 = image_j.data.data() + (static_cast<std::size_t>(ya) * wj + xa) * nc;
      const float* p10 = image_j.data.data() + (static_cast<std::size_t>(ya) * wj + xb) * nc;
      const float* p01 = image_j.data.data() + (static_cast<std::size_t>(yb) * wj + xa) * nc;
      const float* p11 = image_j.data.data() + (static_cast<std::size_t>(yb) * wj + xb) * nc;
      float* dst = out.image.data.data() + i * nc;
      for (int c = 0; c < nc; ++c) {
        const double top = (1.0 - ax) * static_cast<double>(p00[c]) + ax * static_cast<double>(p10[c]);
        const double bottom = (1.0 - ax) * static_cast<double>(p01[c]) + ax * static_cast<double>(p11[c]);
        dst[c] = static_cast<float>((1.0 - ay) * top + ay * bottom);
      }
      out.valid[i] = 1;
    }
  });
  return out;
}

}  // namespace adf::bake
