#pragma once
// Backward warping: the paper's I_i' = I_j sampled at the flow targets of frame i's pixels.
//
// Pixel (x, y) of frame i (centre (x + 0.5, y + 0.5)) reads image j at the continuous point
// (x + 0.5 + u, y + 0.5 + v), i.e. at index coordinates (x + u, y + v), with bilinear
// interpolation of the four neighbouring pixel centres. A sample is valid when the flow is finite
// and the point lies in image j's area [0, W) x [0, H) (the validity rule of flow_from_depth);
// within half a pixel of the border the outermost pixel centres are extended (clamped taps).
// Invalid samples are 0 in every channel. Parallel over rows, deterministic.
#include <cstdint>
#include <vector>

#include "adf/bake/flow_field.h"
#include "adf/core/image.h"

namespace adf::bake {

struct WarpResult {
  ImageF image;                     // frame i's size, image j's channels
  std::vector<std::uint8_t> valid;  // per pixel of frame i: 1 = sampled inside image j
};

// flow: frame i -> j (its own validity mask is not consulted; combine it with `valid`).
WarpResult warp_bilinear(const ImageF& image_j, const FlowField& flow);

}  // namespace adf::bake
