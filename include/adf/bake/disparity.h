#pragma once
// A dense disparity map of a rectified stereo view, in pixels (stereo_pairs.h): pixel (x, y) of
// the left view matches (x - d, y) of the right view; pixel (x, y) of the right view matches
// (x + d, y) of the left view. d = fx * b / Z with Z the view's own z-depth. The validity mask
// is optional as in FlowField: empty means every pixel is valid; otherwise 1 = valid.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "adf/bake/flow_field.h"

namespace adf::bake {

struct DisparityMap {
  int width = 0;
  int height = 0;
  std::vector<float> disparity_px;  // row-major, width * height
  std::vector<std::uint8_t> valid;  // empty (all valid) or width * height, 1 = valid

  DisparityMap() = default;
  DisparityMap(int w, int h, bool with_valid)
      : width(w), height(h), disparity_px(static_cast<std::size_t>(w) * h, 0.0f),
        valid(with_valid ? static_cast<std::size_t>(w) * h : 0, 1) {}
  std::size_t num_pixels() const { return static_cast<std::size_t>(width) * height; }
  bool is_valid(std::size_t p) const { return valid.empty() || valid[p] != 0; }
};

// d = fx_px * baseline / depth_z per pixel (baseline and depth in one unit), NaN where the depth
// is not finite or <= 0. Computed in double, stored as float.
void disparity_from_depth(std::span<const float> depth_z, double fx_px, double baseline,
                          std::span<float> disparity_px);

// The flow of a rectified view towards the other one: (-d, 0) for the left view, (+d, 0) for the
// right one (sign -1 and +1); a NaN disparity gives (NaN, NaN). The validity mask is copied.
FlowField disparity_flow(const DisparityMap& disparity, float sign);

}  // namespace adf::bake
