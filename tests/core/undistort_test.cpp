#include "adf/core/undistort.h"

#include <gtest/gtest.h>

#include <cmath>

namespace adf {
namespace {

// A smooth pattern on the undistorted normalised image plane (x/z, y/z): what an ideal pinhole
// camera sees of a textured plane facing it.
double pattern(double x, double y, int c) {
  return 0.5 + 0.35 * std::sin(9.0 * x + 2.0 * c) * std::cos(7.0 * y - c);
}

// The photo a distorted camera takes of that pattern: each pixel centre undistorted (the
// camera's own iterative inverse) and the pattern read there.
Image8 photo_of_pattern(const Camera& cam) {
  Image8 img(cam.width, cam.height);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d ray = cam.pixel_center_ray(x, y);
      for (int c = 0; c < 3; ++c)
        img.pixel(x, y)[c] = static_cast<std::uint8_t>(std::lround(255.0 * pattern(ray.x(), ray.y(), c)));
    }
  return img;
}

Camera opencv_camera(int w, int h, double k1, double k2, double p1, double p2) {
  Camera c;
  c.model = CameraModel::OpenCV;
  c.width = w, c.height = h;
  c.fx = 0.9 * w, c.fy = 0.92 * w;
  c.cx = 0.52 * w, c.cy = 0.47 * h;
  c.k1 = k1, c.k2 = k2, c.p1 = p1, c.p2 = p2;
  return c;
}

// Without distortion and with an integer size ratio, the samples land on photo pixel centres:
// the result is the box downscale the training images get, up to that function's 8-bit rounding.
TEST(Undistort, DistortionFreeIntegerRatioIsTheBoxDownscale) {
  Image8 photo(96, 72);
  for (size_t i = 0; i < photo.rgb.size(); ++i) photo.rgb[i] = static_cast<std::uint8_t>((i * 37 + i / 7) % 251);
  Camera cam;
  cam.model = CameraModel::Pinhole;
  cam.width = 96, cam.height = 72, cam.fx = 80, cam.fy = 81, cam.cx = 47.3, cam.cy = 35.9;
  const Camera small = cam.downscaled(4);
  const UndistortedImage u = undistort_to_pinhole(photo, cam, small);
  EXPECT_EQ(u.samples_per_axis, 4);
  const Image8 box = downscale_box(photo, 4);
  ASSERT_EQ(u.rgb.width, box.width);
  for (size_t i = 0; i < box.rgb.size(); ++i)
    ASSERT_NEAR(u.rgb.data[i] * 255.0f, box.rgb[i], 0.5f + 1e-3f) << i;  // 0.5: the box's rounding to 8 bits
  for (std::uint8_t inside : u.inside) EXPECT_EQ(inside, 1);
}

// Closed form: the undistorted photo of the pattern is the pattern itself on the pinhole's rays.
TEST(Undistort, RecoversThePatternThroughRadialTangentialDistortion) {
  for (double k1 : {-0.25, 0.15}) {
    const Camera photo_cam = opencv_camera(320, 240, k1, 0.05, 0.002, -0.001);
    const Image8 photo = photo_of_pattern(photo_cam);
    Camera pinhole = photo_cam;
    pinhole.model = CameraModel::Pinhole;
    pinhole.k1 = pinhole.k2 = pinhole.p1 = pinhole.p2 = 0.0;
    const UndistortedImage u = undistort_to_pinhole(photo, photo_cam, pinhole);
    EXPECT_EQ(u.samples_per_axis, 1);
    double worst = 0.0;
    int outside = 0;
    for (int y = 0; y < pinhole.height; ++y)
      for (int x = 0; x < pinhole.width; ++x) {
        const size_t p = static_cast<size_t>(y) * pinhole.width + x;
        const Eigen::Vector2d at = photo_cam.project(pinhole.pixel_center_ray(x, y));
        const bool inside = at.x() >= 0 && at.y() >= 0 && at.x() < photo.width && at.y() < photo.height;
        ASSERT_EQ(u.inside[p] != 0, inside) << x << "," << y;
        // Within a pixel of the photo's border the bilinear read is clamped: skip it.
        if (!(at.x() >= 1 && at.y() >= 1 && at.x() < photo.width - 1 && at.y() < photo.height - 1)) {
          outside += !inside;
          continue;
        }
        const Eigen::Vector3d ray = pinhole.pixel_center_ray(x, y);
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, std::abs(static_cast<double>(u.rgb.data[p * 3 + c]) - pattern(ray.x(), ray.y(), c)));
      }
    // 2.5/255: the photo's 8-bit rounding (0.5) plus bilinear interpolation of a pattern whose
    // curvature reaches ~0.35 * 9^2 per unit^2 at ~1/290 units a pixel (~1.2/255 at most here).
    EXPECT_LT(worst, 2.5 / 255.0) << "k1 " << k1;
    // Pincushion (k1 > 0) pushes the pinhole's corners out of the photo; barrel keeps them in.
    if (k1 > 0) {
      EXPECT_GT(outside, 0);
    } else {
      EXPECT_EQ(outside, 0);
    }
  }
}

// A photo larger than the output is filtered: a fine checkerboard (period 2 photo pixels)
// undistorted to a quarter of the size averages to grey instead of aliasing to black or white.
TEST(Undistort, SmallerOutputIsFilteredNotPointSampled) {
  const Camera photo_cam = opencv_camera(400, 300, -0.1, 0.01, 0.0, 0.0);
  Image8 photo(400, 300);
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 400; ++x)
      for (int c = 0; c < 3; ++c) photo.pixel(x, y)[c] = ((x + y) % 2) ? 255 : 0;
  Camera out = photo_cam.downscaled(4);
  out.model = CameraModel::Pinhole;
  out.k1 = out.k2 = 0.0;
  const UndistortedImage u = undistort_to_pinhole(photo, photo_cam, out);
  EXPECT_EQ(u.samples_per_axis, 4);
  for (int y = 10; y < out.height - 10; ++y)
    for (int x = 10; x < out.width - 10; ++x)
      // 0.12: 16 bilinear samples of a checkerboard under a distortion that stretches the
      // footprint by a few percent; point sampling gives errors up to 0.5.
      ASSERT_NEAR(u.rgb.at(x, y, 0), 0.5, 0.12) << x << "," << y;
}

}  // namespace
}  // namespace adf
