#include "adf/bake/flow_viz.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "adf/core/error.h"

namespace adf::bake {
namespace {

std::array<Rgb8, kColorWheelSize> make_color_wheel() {
  constexpr int kRY = 15, kYG = 6, kGC = 4, kCB = 11, kBM = 13, kMR = 6;
  static_assert(kRY + kYG + kGC + kCB + kBM + kMR == kColorWheelSize);
  std::array<Rgb8, kColorWheelSize> wheel{};
  // floor(255 * i / n) in integers.
  auto ramp = [](int i, int n) { return static_cast<std::uint8_t>(255 * i / n); };
  int col = 0;
  for (int i = 0; i < kRY; ++i) wheel[col++] = {255, ramp(i, kRY), 0};
  for (int i = 0; i < kYG; ++i) wheel[col++] = {static_cast<std::uint8_t>(255 - ramp(i, kYG)), 255, 0};
  for (int i = 0; i < kGC; ++i) wheel[col++] = {0, 255, ramp(i, kGC)};
  for (int i = 0; i < kCB; ++i) wheel[col++] = {0, static_cast<std::uint8_t>(255 - ramp(i, kCB)), 255};
  for (int i = 0; i < kBM; ++i) wheel[col++] = {ramp(i, kBM), 0, 255};
  for (int i = 0; i < kMR; ++i) wheel[col++] = {255, 0, static_cast<std::uint8_t>(255 - ramp(i, kMR))};
  return wheel;
}

double normaliser(const FlowField& flow, const FlowVizOptions& options) {
  if (options.max_flow_px > 0.0f) return options.max_flow_px;
  double max_rad = 0.0;
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    if (!flow.valid.empty() && flow.valid[i] == 0) continue;
    const double u = flow.uv[2 * i], v = flow.uv[2 * i + 1];
    const double rad = std::sqrt(u * u + v * v);
    if (std::isfinite(rad)) max_rad = std::max(max_rad, rad);
  }
  return max_rad + 1e-5;
}

}  // namespace

const std::array<Rgb8, kColorWheelSize>& flow_color_wheel() {
  static const std::array<Rgb8, kColorWheelSize> wheel = make_color_wheel();
  return wheel;
}

Rgb8 flow_uv_to_rgb(double u, double v) {
  if (!std::isfinite(u) || !std::isfinite(v)) return {0, 0, 0};
  const auto& wheel = flow_color_wheel();
  const double rad = std::sqrt(u * u + v * v);
  const double a = std::atan2(-v, -u) / std::numbers::pi;
  const double fk = (a + 1.0) / 2.0 * (kColorWheelSize - 1);
  const int k0 = std::clamp(static_cast<int>(std::floor(fk)), 0, kColorWheelSize - 1);
  const int k1 = k0 + 1 == kColorWheelSize ? 0 : k0 + 1;
  const double f = fk - k0;
  Rgb8 rgb{};
  for (int c = 0; c < 3; ++c) {
    const double col0 = wheel[k0][c] / 255.0, col1 = wheel[k1][c] / 255.0;
    double col = (1.0 - f) * col0 + f * col1;
    col = rad <= 1.0 ? 1.0 - rad * (1.0 - col) : col * 0.75;
    rgb[c] = static_cast<std::uint8_t>(std::clamp(std::floor(255.0 * col), 0.0, 255.0));
  }
  return rgb;
}

void FlowVizOptions::check() const {
  if (!(max_flow_px >= 0.0f) || !std::isfinite(max_flow_px))
    throw_input_error("FlowVizOptions", "max_flow_px",
                      "expected 0 (normalise by the largest flow) or a positive number of pixels, got " +
                          std::to_string(max_flow_px));
}

Image8 flow_to_rgb(const FlowField& flow, const FlowVizOptions& options) {
  options.check();
  ADF_CHECK(flow.uv.size() == flow.num_pixels() * 2, "flow uv size");
  const double scale = 1.0 / normaliser(flow, options);
  Image8 out(flow.width, flow.height);
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    const Rgb8 rgb = flow_uv_to_rgb(static_cast<double>(flow.uv[2 * i]) * scale, static_cast<double>(flow.uv[2 * i + 1]) * scale);
    std::copy(rgb.begin(), rgb.end(), out.rgb.begin() + static_cast<std::ptrdiff_t>(3 * i));
  }
  return out;
}

Image8 flow_validity_side_by_side(const FlowField& flow, const FlowVizOptions& options, const Image8* frame_i) {
  const Image8 colours = flow_to_rgb(flow, options);
  if (frame_i != nullptr)
    ADF_CHECK(frame_i->width == flow.width && frame_i->height == flow.height, "frame size differs from the flow's");
  const Image8& base = frame_i != nullptr ? *frame_i : colours;
  Image8 out(2 * flow.width, flow.height);
  for (int y = 0; y < flow.height; ++y) {
    for (int x = 0; x < flow.width; ++x) {
      std::copy_n(colours.pixel(x, y), 3, out.pixel(x, y));
      const std::uint8_t* src = base.pixel(x, y);
      std::uint8_t* dst = out.pixel(flow.width + x, y);
      if (flow.is_valid(x, y)) {
        std::copy_n(src, 3, dst);
      } else {
        const float tint[3] = {255.0f, 0.0f, 0.0f};
        for (int c = 0; c < 3; ++c)
          dst[c] = static_cast<std::uint8_t>(std::lround(0.35f * static_cast<float>(src[c]) + 0.65f * tint[c]));
      }
    }
  }
  return out;
}

}  // namespace adf::bake
