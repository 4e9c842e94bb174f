#pragma once
// A dense optical-flow field of frame i towards frame j, in pixels.
//
// Pixel (x, y) of frame i (centre (x + 0.5, y + 0.5), docs/conventions.md) moves to
// (x + 0.5 + u, y + 0.5 + v) in frame j. The validity mask is optional: empty means every pixel
// is valid; otherwise 1 = valid, 0 = invalid (occluded, out of frame or rejected by a mask).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace adf::bake {

struct FlowField {
  int width = 0;
  int height = 0;
  std::vector<float> uv;             // row-major, interleaved (u, v) flow_px, size width * height * 2
  std::vector<std::uint8_t> valid;   // empty (all valid) or size width * height, 1 = valid

  FlowField() = default;
  // Zero flow; with_valid adds an all-valid mask.
  FlowField(int w, int h, bool with_valid)
      : width(w), height(h), uv(static_cast<std::size_t>(w) * h * 2, 0.0f),
        valid(with_valid ? static_cast<std::size_t>(w) * h : 0, 1) {}

  std::size_t num_pixels() const { return static_cast<std::size_t>(width) * height; }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width + x; }
  bool has_valid() const { return !valid.empty(); }
  bool is_valid(int x, int y) const { return valid.empty() || valid[index(x, y)] != 0; }
  float u(int x, int y) const { return uv[index(x, y) * 2]; }
  float v(int x, int y) const { return uv[index(x, y) * 2 + 1]; }
  void set(int x, int y, float u_px, float v_px) {
    uv[index(x, y) * 2] = u_px;
    uv[index(x, y) * 2 + 1] = v_px;
  }
  // Adds an all-valid mask when there is none yet.
  void ensure_valid_mask() {
    if (valid.empty()) valid.assign(num_pixels(), 1);
  }
};

}  // namespace adf::bake
