#pragma once
// Resampling a photo taken through a distorted lens to a pinhole camera with the same pose: the
// real photo as the bake's pinhole renderer would see it (`adf validate`).
//
// Output pixel (u, v) is the mean of n x n sub-pixel samples at (u + (a + 0.5) / n,
// v + (b + 0.5) / n), a, b in [0, n): each goes through the pinhole's K^-1 to a ray, through
// photo_camera.project (its lens distortion) to a point of the photo, and is read there with
// bilinear interpolation between pixel centres. The mean is a box filter over the pixel's
// footprint, so a photo larger than the output is filtered, not point-sampled:
// n = ceil(photo focal length / output focal length), which spaces the samples at most one
// photo pixel apart. For a distortion-free photo whose size is an integer multiple n of the
// output's, the samples land on photo pixel centres and the result is downscale_box(photo, n)
// (the filter the training images went through), exactly.
// A sample outside the photo's pixel centres reads the nearest edge pixel; an output pixel
// whose centre maps outside the photo area [0, W) x [0, H) is marked outside (`inside` 0).
#include <cstdint>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/image.h"

namespace adf {

struct UndistortedImage {
  ImageF rgb;                        // pinhole's size, 3 channels in [0, 1]
  std::vector<std::uint8_t> inside;  // per output pixel: 1 = its centre maps into the photo
  int samples_per_axis = 1;          // n above
};

// photo_camera: the photo's intrinsics at the photo's own resolution (photo.width x height);
// pinhole: the output camera (its distortion terms are ignored). Parallel over rows,
// deterministic.
UndistortedImage undistort_to_pinhole(const Image8& photo, const Camera& photo_camera, const Camera& pinhole);

// 8-bit copy of a float RGB image in [0, 1] (rounded, clamped).
Image8 to_image8(const ImageF& rgb);

}  // namespace adf
