#include "adf/eval/indirect_metrics.h"

#include <cmath>
#include <limits>
#include <string>

#include "adf/bake/ssim.h"
#include "adf/bake/warp.h"
#include "adf/core/error.h"

namespace adf::eval {
namespace {

std::string size_str(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

void IndirectSums::add(const IndirectSums& other) {
  pixels += other.pixels;
  s_loss_sum += other.s_loss_sum;
  p_loss_sum += other.p_loss_sum;
}

IndirectSums indirect_sums(const Image8& frame_i, const Image8& frame_j, const bake::FlowField& flow_i_to_j,
                           std::span<const std::uint8_t> occluded) {
  if (frame_j.width != frame_i.width || frame_j.height != frame_i.height)
    throw_input_error("frame j", "size",
                      "expected " + size_str(frame_i.width, frame_i.height) + " as frame i, got " +
                          size_str(frame_j.width, frame_j.height));
  if (flow_i_to_j.width != frame_i.width || flow_i_to_j.height != frame_i.height)
    throw_input_error("flow", "size",
                      "expected " + size_str(frame_i.width, frame_i.height) + " as the frames, got " +
                          size_str(flow_i_to_j.width, flow_i_to_j.height));
  const std::size_t n = flow_i_to_j.num_pixels();
  if (!occluded.empty() && occluded.size() != n)
    throw_input_error("occlusion mask", "size",
                      "expected " + std::to_string(n) + " pixels, got " + std::to_string(occluded.size()));

  const ImageF image_i = bake::to_float_image(frame_i);
  bake::WarpResult warped = bake::warp_bilinear(bake::to_float_image(frame_j), flow_i_to_j);
  const int channels = image_i.channels;
  for (std::size_t p = 0; p < n; ++p)
    if (!warped.valid[p])
      for (int c = 0; c < channels; ++c)
        warped.image.data[p * channels + c] = image_i.data[p * channels + c];

  const bake::SsimResult ssim = bake::ssim(image_i, warped.image);
  IndirectSums sums;
  for (std::size_t p = 0; p < n; ++p) {
    if (!warped.valid[p] || (!occluded.empty() && occluded[p])) continue;
    double abs_diff = 0.0;
    for (int c = 0; c < channels; ++c)
      abs_diff += std::abs(static_cast<double>(image_i.data[p * channels + c]) -
                           static_cast<double>(warped.image.data[p * channels + c]));
    ++sums.pixels;
    sums.s_loss_sum += 1.0 - static_cast<double>(ssim.map.data[p]);
    sums.p_loss_sum += 255.0 * abs_diff / channels;
  }
  return sums;
}

IndirectMetrics indirect_metrics_from_sums(const IndirectSums& sums) {
  IndirectMetrics m;
  m.pixels = sums.pixels;
  if (sums.pixels == 0) {
    m.s_loss = m.p_loss_255 = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  const double count = static_cast<double>(sums.pixels);
  m.s_loss = sums.s_loss_sum / count;
  m.p_loss_255 = sums.p_loss_sum / count;
  return m;
}

}  // namespace adf::eval
