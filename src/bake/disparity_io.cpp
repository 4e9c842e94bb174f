#include "adf/bake/disparity_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "adf/bake/flow_io.h"
#include "adf/core/error.h"
#include "png16.h"

namespace adf::bake {
namespace {

void check_disparity_shape(const DisparityMap& disparity) {
  ADF_CHECK(disparity.width > 0 && disparity.height > 0, "disparity map is empty");
  ADF_CHECK(disparity.disparity_px.size() == disparity.num_pixels(), "disparity size");
  ADF_CHECK(disparity.valid.empty() || disparity.valid.size() == disparity.num_pixels(), "disparity valid size");
}

}  // namespace

void write_disparity_kitti_png(const std::filesystem::path& path, const DisparityMap& disparity) {
  check_disparity_shape(disparity);
  std::vector<std::uint16_t> pixels(disparity.num_pixels(), 0);
  for (std::size_t p = 0; p < disparity.num_pixels(); ++p) {
    const float d = disparity.disparity_px[p];
    if (!std::isfinite(d) || !disparity.is_valid(p)) continue;
    // In double: d * 256 rounds exactly for every float d in range.
    const double scaled = std::clamp(static_cast<double>(d) * 256.0, 1.0, 65535.0);
    pixels[p] = static_cast<std::uint16_t>(std::lround(scaled));
  }
  write_png16(path, disparity.width, disparity.height, 1, pixels);
}

DisparityMap read_disparity_kitti_png(const std::filesystem::path& path) {
  const Png16 png = read_png16(path, 1, "KITTI disparity PNG", "1 channel (disparity x 256)");
  DisparityMap disparity(png.width, png.height, true);
  for (std::size_t p = 0; p < disparity.num_pixels(); ++p) {
    disparity.disparity_px[p] = static_cast<float>(png.pixels[p]) / 256.0f;
    disparity.valid[p] = png.pixels[p] != 0 ? 1 : 0;
  }
  return disparity;
}

void write_disparity_pfm(const std::filesystem::path& path, const DisparityMap& disparity) {
  check_disparity_shape(disparity);
  ImageF image(disparity.width, disparity.height, 1);
  for (std::size_t p = 0; p < disparity.num_pixels(); ++p) {
    const float d = disparity.disparity_px[p];
    image.data[p] = std::isfinite(d) && disparity.is_valid(p) ? d : kUnknownFlowPx;
  }
  write_pfm(path, image);
}

DisparityMap read_disparity_pfm(const std::filesystem::path& path) {
  const ImageF image = read_pfm(path);
  if (image.channels != 1)
    throw_input_error(path.string(), "header", "expected a 1-channel 'Pf' disparity file, got a 3-channel 'PF' file");
  DisparityMap disparity(image.width, image.height, false);
  for (std::size_t p = 0; p < disparity.num_pixels(); ++p) {
    const float d = image.data[p];
    disparity.disparity_px[p] = d;
    if (!std::isfinite(d) || std::fabs(d) >= kUnknownFlowThresholdPx) {
      if (disparity.valid.empty()) disparity.valid.assign(disparity.num_pixels(), 1);
      disparity.valid[p] = 0;
    }
  }
  return disparity;
}

}  // namespace adf::bake
