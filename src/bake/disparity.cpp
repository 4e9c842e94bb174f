#include "adf/bake/disparity.h"

#include <cmath>
#include <limits>

#include "adf/core/error.h"

namespace adf::bake {

void disparity_from_depth(std::span<const float> depth_z, double fx_px, double baseline,
                          std::span<float> disparity_px) {
  ADF_CHECK(depth_z.size() == disparity_px.size(), "disparity_from_depth: sizes differ");
  const double fb = fx_px * baseline;
  for (std::size_t p = 0; p < depth_z.size(); ++p) {
    const float z = depth_z[p];
    disparity_px[p] = std::isfinite(z) && z > 0.0f ? static_cast<float>(fb / static_cast<double>(z))
                                                   : std::numeric_limits<float>::quiet_NaN();
  }
}

FlowField disparity_flow(const DisparityMap& disparity, float sign) {
  FlowField flow(disparity.width, disparity.height, false);
  for (std::size_t p = 0; p < disparity.num_pixels(); ++p) {
    const float d = disparity.disparity_px[p];
    flow.uv[2 * p] = sign * d;
    flow.uv[2 * p + 1] = std::isnan(d) ? d : 0.0f;
  }
  flow.valid = disparity.valid;
  return flow;
}

}  // namespace adf::bake
