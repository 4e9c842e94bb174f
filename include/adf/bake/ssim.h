#pragma once
// Structural similarity (Wang et al. 2004) and the paper's M_ssim = 1 - SSIM(I_i, I_i') (Eq. 10).
//
// Matches scikit-image's structural_similarity(gaussian_weights=True, sigma=1.5,
// use_sample_covariance=False, data_range=L, channel_axis=-1):
//  - local statistics are a separable Gaussian filter, sigma 1.5, truncated at radius
//    int(3.5 * sigma + 0.5) = 5 (an 11 x 11 window), weights normalised to sum 1;
//  - the image borders are handled by half-sample symmetric reflection (scipy.ndimage's
//    'reflect' mode: ... c b a | a b c ... ), so the map has a value at every pixel;
//  - mu_a, mu_b, var_a = E[a^2] - mu_a^2, var_b, cov = E[ab] - mu_a mu_b (population, no
//    N/(N-1) correction), C1 = (0.01 L)^2, C2 = (0.03 L)^2,
//    SSIM = (2 mu_a mu_b + C1)(2 cov + C2) / ((mu_a^2 + mu_b^2 + C1)(var_a + var_b + C2));
//  - the per-pixel map of a multi-channel image is the mean of the per-channel maps;
//  - the mean SSIM is the mean of the map over the interior, cropping `radius` pixels on each
//    side as scikit-image does (over all pixels when the image is too small to crop).
// Two flat, equal patches have SSIM 1 (both factors are C/C), so textureless regions are never
// rejected by M_ssim alone.
#include <span>

#include "adf/core/image.h"

namespace adf::bake {

struct SsimOptions {
  double data_range = 1.0;  // L: 1 for images in [0, 1] (Image8 inputs are scaled to [0, 1])
  double sigma = 1.5;
  double truncate = 3.5;    // window radius = int(truncate * sigma + 0.5)
  double k1 = 0.01, k2 = 0.03;
  void check() const;
  int radius() const;
};

struct SsimResult {
  ImageF map;          // 1 channel, SSIM per pixel (mean over channels)
  double mean = 0.0;   // scikit-image's mean SSIM (interior crop)
};

// Images of the same size and channel count.
SsimResult ssim(const ImageF& a, const ImageF& b, const SsimOptions& options = {});
SsimResult ssim(const Image8& a, const Image8& b, const SsimOptions& options = {});

// M_ssim = 1 - SSIM per pixel.
ImageF ssim_error_map(const ImageF& ssim_map);

// Mean of a 1-channel map over its interior, `crop` pixels in from each side (all pixels when
// the image is not larger than 2 * crop in either direction).
double mean_over_interior(const ImageF& map, int crop);

// An 8-bit RGB image as float RGB in [0, 1].
ImageF to_float_image(const Image8& image);

}  // namespace adf::bake
