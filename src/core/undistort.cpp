#include "adf/core/undistort.h"

#include <algorithm>
#include <cmath>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf {
namespace {

// Bilinear read at continuous pixel coordinates (pixel centres at +0.5), clamped to the centres.
void sample_bilinear(const Image8& img, double px, double py, double out[3]) {
  const double fx = std::clamp(px - 0.5, 0.0, img.width - 1.0);
  const double fy = std::clamp(py - 0.5, 0.0, img.height - 1.0);
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  const double ax = fx - x0, ay = fy - y0;
  const std::uint8_t *p00 = img.pixel(x0, y0), *p10 = img.pixel(x1, y0);
  const std::uint8_t *p01 = img.pixel(x0, y1), *p11 = img.pixel(x1, y1);
  for (int c = 0; c < 3; ++c) {
    const double top = (1.0 - ax) * p00[c] + ax * p10[c];
    const double bottom = (1.0 - ax) * p01[c] + ax * p11[c];
    out[c] = (1.0 - ay) * top + ay * bottom;
  }
}

}  // namespace

UndistortedImage undistort_to_pinhole(const Image8& photo, const Camera& photo_camera, const Camera& pinhole) {
  ADF_CHECK(photo.width > 0 && photo.height > 0 && pinhole.width > 0 && pinhole.height > 0,
            "undistorting an empty image");
  UndistortedImage out;
  out.rgb = ImageF(pinhole.width, pinhole.height, 3);
  out.inside.assign(static_cast<size_t>(pinhole.width) * pinhole.height, 0);
  const double ratio = std::max(photo_camera.fx / pinhole.fx, photo_camera.fy / pinhole.fy);
  // 1e-9: a ratio that is an integer up to rounding (fx * 4 / fx) must not round up to 5.
  const int n = std::max(1, static_cast<int>(std::ceil(ratio - 1e-9)));
  out.samples_per_axis = n;
  const double inv_n = 1.0 / n, inv_count = 1.0 / (n * n * 255.0);
  const auto to_photo = [&](double u, double v) {
    const Eigen::Vector3d ray((u - pinhole.cx) / pinhole.fx, (v - pinhole.cy) / pinhole.fy, 1.0);
    return photo_camera.project(ray);
  };
  parallel_for(0, pinhole.height, 4, [&](std::int64_t y) {
    for (int x = 0; x < pinhole.width; ++x) {
      double sum[3] = {0.0, 0.0, 0.0};
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
          const Eigen::Vector2d p = to_photo(x + (a + 0.5) * inv_n, static_cast<double>(y) + (b + 0.5) * inv_n);
          double rgb[3];
          sample_bilinear(photo, p.x(), p.y(), rgb);
          for (int c = 0; c < 3; ++c) sum[c] += rgb[c];
        }
      const size_t idx = static_cast<size_t>(y) * pinhole.width + x;
      for (int c = 0; c < 3; ++c) out.rgb.data[idx * 3 + c] = static_cast<float>(sum[c] * inv_count);
      const Eigen::Vector2d centre = to_photo(x + 0.5, static_cast<double>(y) + 0.5);
      out.inside[idx] = centre.x() >= 0.0 && centre.y() >= 0.0 && centre.x() < photo.width && centre.y() < photo.height;
    }
  });
  return out;
}

Image8 to_image8(const ImageF& rgb) {
  ADF_CHECK(rgb.channels == 3, "to_image8 expects 3 channels");
  Image8 out(rgb.width, rgb.height);
  for (size_t i = 0; i < rgb.data.size(); ++i)
    out.rgb[i] = static_cast<std::uint8_t>(std::lround(std::clamp(rgb.data[i], 0.0f, 1.0f) * 255.0f));
  return out;
}

}  // namespace adf
