#include "adf/bake/ssim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "adf/core/error.h"
#include "adf/core/random.h"

namespace adf::bake {
namespace {

// scipy.ndimage 'reflect' by repeated folding (written independently of the library's modulo).
int fold(int i, int n) {
  while (i < 0 || i >= n) {
    if (i < 0) i = -i - 1;
    if (i >= n) i = 2 * n - i - 1;
  }
  return i;
}

// Straightforward reference: direct 2D Gaussian window (outer product of the normalised 1D
// weights, sigma 1.5, radius 5) in double, per channel, mean over channels.
std::vector<double> reference_ssim_map(const ImageF& a, const ImageF& b) {
  const int r = 5;
  std::vector<double> g(2 * r + 1);
  double sum = 0.0;
  for (int k = -r; k <= r; ++k) sum += g[k + r] = std::exp(-k * k / (2.0 * 1.5 * 1.5));
  for (double& v : g) v /= sum;
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  std::vector<double> map(static_cast<std::size_t>(a.width) * a.height, 0.0);
  for (int c = 0; c < a.channels; ++c)
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) {
        double ma = 0, mb = 0, maa = 0, mbb = 0, mab = 0;
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const double w = g[dy + r] * g[dx + r];
            const double va = a.at(fold(x + dx, a.width), fold(y + dy, a.height), c);
            const double vb = b.at(fold(x + dx, b.width), fold(y + dy, b.height), c);
            ma += w * va, mb += w * vb, maa += w * va * va, mbb += w * vb * vb, mab += w * va * vb;
          }
        const double va = maa - ma * ma, vb = mbb - mb * mb, cov = mab - ma * mb;
        map[static_cast<std::size_t>(y) * a.width + x] +=
            (2 * ma * mb + c1) * (2 * cov + c2) / ((ma * ma + mb * mb + c1) * (va + vb + c2)) / a.channels;
      }
  return map;
}

ImageF noise_image(int w, int h, int channels, std::uint64_t seed) {
  Pcg32 rng(seed);
  ImageF image(w, h, channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        image.at(x, y, c) = 0.5f + 0.3f * std::sin(0.4f * static_cast<float>(x + 2 * c)) *
                                       std::cos(0.3f * static_cast<float>(y)) + 0.15f * (rng.next_float() - 0.5f);
  return image;
}

TEST(Ssim, IdenticalImagesGiveOne) {
  const ImageF a = noise_image(30, 20, 3, 1);
  const SsimResult s = ssim(a, a);
  for (float v : s.map.data) EXPECT_NEAR(v, 1.0f, 1e-6);  // 1e-6: float32 storage of the map
  EXPECT_NEAR(s.mean, 1.0, 1e-6);
}

TEST(Ssim, FlatImagesFollowTheLuminanceTerm) {
  ImageF a(16, 12, 1), b(16, 12, 1);
  for (float& v : a.data) v = 0.3f;
  for (float& v : b.data) v = 0.5f;
  const SsimResult s = ssim(a, b);
  const double c1 = 1e-4;
  const double mu_a = 0.3f, mu_b = 0.5f;  // the float32 values
  const double expected = (2 * mu_a * mu_b + c1) / (mu_a * mu_a + mu_b * mu_b + c1);  // contrast term C2/C2
  for (float v : s.map.data) EXPECT_NEAR(v, expected, 1e-6);  // 1e-6: float32 map
}

TEST(Ssim, ConstantOffsetKeepsStructureAndLowersLuminance) {
  const ImageF a = noise_image(24, 18, 1, 2);
  ImageF b = a;
  for (float& v : b.data) v += 0.1f;
  const SsimResult s = ssim(a, b);
  const std::vector<double> ref = reference_ssim_map(a, b);
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(s.map.data[i], ref[i], 1e-5);  // 1e-5: float32 inputs and map, double sums
    EXPECT_LT(s.map.data[i], 1.0f);
    EXPECT_GT(s.map.data[i], 0.9f);  // only the luminance term drops (mean ~0.5 vs ~0.6)
  }
}

TEST(Ssim, MatchesADirectDoubleReference) {
  for (const auto& [w, h, seed] : {std::tuple{37, 29, 3}, std::tuple{8, 7, 4}, std::tuple{3, 40, 5}}) {
    const ImageF a = noise_image(w, h, 3, static_cast<std::uint64_t>(seed));
    const ImageF b = noise_image(w, h, 3, static_cast<std::uint64_t>(seed) + 100);
    const SsimResult s = ssim(a, b);
    const std::vector<double> ref = reference_ssim_map(a, b);
    double interior = 0.0;
    int count = 0;
    const bool crop = w > 10 && h > 10;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double r = ref[static_cast<std::size_t>(y) * w + x];
        EXPECT_NEAR(s.map.at(x, y), r, 1e-5) << w << "x" << h << " at " << x << "," << y;  // float32 map
        if (!crop || (x >= 5 && x < w - 5 && y >= 5 && y < h - 5)) interior += r, ++count;
      }
    EXPECT_NEAR(s.mean, interior / count, 1e-6);  // 1e-6: mean of float32 values
    EXPECT_LT(s.mean, 0.9);  // different noise: clearly below 1, so the test can fail
  }
}

TEST(Ssim, Image8InputIsScaledToUnitRange) {
  Image8 a(12, 11), b(12, 11);
  Pcg32 rng(9);
  for (auto& v : a.rgb) v = static_cast<std::uint8_t>(rng.next_below(256));
  for (std::size_t i = 0; i < b.rgb.size(); ++i) b.rgb[i] = static_cast<std::uint8_t>((a.rgb[i] + 40) % 256);
  const SsimResult s8 = ssim(a, b);
  const SsimResult sf = ssim(to_float_image(a), to_float_image(b));
  EXPECT_EQ(s8.map.data, sf.map.data);
  const ImageF err = ssim_error_map(s8.map);
  for (std::size_t i = 0; i < err.data.size(); ++i) EXPECT_EQ(err.data[i], 1.0f - s8.map.data[i]);
}

TEST(Ssim, OptionsAreChecked) {
  SsimOptions options;
  EXPECT_EQ(options.radius(), 5);  // int(3.5 * 1.5 + 0.5): scikit-image's 11 x 11 window
  options.data_range = 0.0;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.sigma = -1.0;
  EXPECT_THROW(options.check(), InputError);
}

}  // namespace
}  // namespace adf::bake
