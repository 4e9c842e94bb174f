#pragma once
// Flow visualisation with the Middlebury colour wheel (Baker et al. 2007), as RAFT's
// flow_viz.py and the flow_vis package draw it: 55 hues (RY 15, YG 6, GC 4, CB 11, BM 13, MR 6),
// hue from the angle atan2(-v, -u), saturation from the magnitude normalised to [0, 1]
// (white at zero flow); normalised magnitudes above 1 keep full saturation and are darkened
// to 75 %. Channels are floor(255 * colour).
#include <array>
#include <cstdint>

#include "adf/bake/flow_field.h"
#include "adf/core/image.h"

namespace adf::bake {

using Rgb8 = std::array<std::uint8_t, 3>;

inline constexpr int kColorWheelSize = 55;
const std::array<Rgb8, kColorWheelSize>& flow_color_wheel();

// Colour of a flow already normalised by the maximum magnitude (RAFT's flow_uv_to_colors).
Rgb8 flow_uv_to_rgb(double u, double v);

struct FlowVizOptions {
  // > 0: flow is divided by this many pixels. 0: by the largest finite magnitude among valid
  // pixels (+ 1e-5, as RAFT's flow_to_image).
  float max_flow_px = 0.0f;
  void check() const;
};

// Flow colours; non-finite flow is drawn black. Validity is not drawn (see below).
Image8 flow_to_rgb(const FlowField& flow, const FlowVizOptions& options = {});

// A 2W x H image: the flow colours on the left; on the right the same colours (or `frame_i`
// when given, the frame the flow starts from) with invalid pixels darkened and tinted red,
// 0.35 * colour + 0.65 * (255, 0, 0).
Image8 flow_validity_side_by_side(const FlowField& flow, const FlowVizOptions& options = {},
                                  const Image8* frame_i = nullptr);

}  // namespace adf::bake
