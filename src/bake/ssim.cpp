#include "adf/bake/ssim.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::bake {
namespace {

// scipy.ndimage 'reflect' (half-sample symmetric) index for any i, period 2n.
int reflect_index(int i, int n) {
  const int period = 2 * n;
  int m = i % period;
  if (m < 0) m += period;
  return m < n ? m : period - 1 - m;
}

std::vector<double> gaussian_weights(double sigma, int radius) {
  std::vector<double> weights(2 * radius + 1);
  double sum = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    weights[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
    sum += weights[k + radius];
  }
  for (double& value : weights) value /= sum;
  return weights;
}

constexpr int kBandRows = 32;  // output rows per band of horizontally filtered statistics
constexpr int kStats = 5;      // a, b, a^2, b^2, ab

}  // namespace

void SsimOptions::check() const {
  if (!(data_range > 0.0) || !std::isfinite(data_range))
    throw_input_error("SsimOptions", "data_range", "expected a positive dynamic range, got " + std::to_string(data_range));
  if (!(sigma > 0.0) || sigma > 20.0)
    throw_input_error("SsimOptions", "sigma", "expected a Gaussian sigma in (0, 20], got " + std::to_string(sigma));
  if (!(truncate > 0.0) || truncate > 10.0)
    throw_input_error("SsimOptions", "truncate", "expected a truncation in (0, 10] sigmas, got " + std::to_string(truncate));
  if (!(k1 > 0.0) || !(k2 > 0.0))
    throw_input_error("SsimOptions", "k1, k2", "expected positive stabilising constants");
}

int SsimOptions::radius() const { return static_cast<int>(truncate * sigma + 0.5); }

ImageF to_float_image(const Image8& image) {
  ImageF out(image.width, image.height, 3);
  for (std::size_t i = 0; i < image.rgb.size(); ++i) out.data[i] = static_cast<float>(image.rgb[i]) / 255.0f;
  return out;
}

SsimResult ssim(const ImageF& a, const ImageF& b, const SsimOptions& options) {
  options.check();
  ADF_CHECK(a.width == b.width && a.height == b.height && a.channels == b.channels, "SSIM of differently sized images");
  ADF_CHECK(a.width > 0 && a.height > 0 && a.channels > 0, "SSIM of an empty image");
  const int w = a.width, h = a.height, nc = a.channels;
  const int r = options.radius();
  const std::vector<double> weights = gaussian_weights(options.sigma, r);
  const double c1 = std::pow(options.k1 * options.data_range, 2);
  const double c2 = std::pow(options.k2 * options.data_range, 2);
  std::vector<int> x_index(static_cast<std::size_t>(w + 2 * r));
  for (int k = 0; k < w + 2 * r; ++k) x_index[k] = reflect_index(k - r, w);

  SsimResult result;
  result.map = ImageF(w, h, 1);
  const int num_bands = (h + kBandRows - 1) / kBandRows;
  parallel_for(0, num_bands, 1, [&](std::int64_t band) {
    const int y0 = static_cast<int>(band) * kBandRows, y1 = std::min(h, y0 + kBandRows);
    const int rows = y1 - y0 + 2 * r;  // horizontally filtered rows y0 - r .. y1 + r - 1
    // Band scratch: kStats planes of `rows` x w doubles, allocated once per band.
    std::vector<double> stats(static_cast<std::size_t>(kStats) * rows * w);
    auto plane = [&](int s, int row) { return stats.data() + (static_cast<std::size_t>(s) * rows + row) * w; };
    for (int c = 0; c < nc; ++c) {
      for (int row = 0; row < rows; ++row) {
        const int y = reflect_index(y0 - r + row, h);
        const float* ra = a.data.data() + static_cast<std::size_t>(y) * w * nc + c;
        const float* rb = b.data.data() + static_cast<std::size_t>(y) * w * nc + c;
        double* sa = plane(0, row);
        double* sb = plane(1, row);
        double* saa = plane(2, row);
        double* sbb = plane(3, row);
        double* sab = plane(4, row);
        for (int x = 0; x < w; ++x) {
          double ma = 0, mb = 0, maa = 0, mbb = 0, mab = 0;
          for (int k = 0; k <= 2 * r; ++k) {
            const std::size_t xi = static_cast<std::size_t>(x_index[x + k]) * nc;
            const double va = ra[xi], vb = rb[xi], wk = weights[k];
            ma += wk * va;
            mb += wk * vb;
            maa += wk * va * va;
            mbb += wk * vb * vb;
            mab += wk * va * vb;
          }
          sa[x] = ma, sb[x] = mb, saa[x] = maa, sbb[x] = mbb, sab[x] = mab;
        }
      }
      for (int y = y0; y < y1; ++y) {
        float* out = result.map.data.data() + static_cast<std::size_t>(y) * w;
        for (int x = 0; x < w; ++x) {
          double m[kStats] = {0, 0, 0, 0, 0};
          for (int k = 0; k <= 2 * r; ++k) {
            const int row = y - y0 + k;
            for (int s = 0; s < kStats; ++s) m[s] += weights[k] * plane(s, row)[x];
          }
          const double mu_a = m[0], mu_b = m[1];
          const double var_a = m[2] - mu_a * mu_a, var_b = m[3] - mu_b * mu_b, cov = m[4] - mu_a * mu_b;
          const double s = ((2.0 * mu_a * mu_b + c1) * (2.0 * cov + c2)) /
                           ((mu_a * mu_a + mu_b * mu_b + c1) * (var_a + var_b + c2));
          out[x] = static_cast<float>((c == 0 ? 0.0 : static_cast<double>(out[x])) + s / nc);
        }
      }
    }
  });
  result.mean = mean_over_interior(result.map, r);
  return result;
}

SsimResult ssim(const Image8& a, const Image8& b, const SsimOptions& options) {
  return ssim(to_float_image(a), to_float_image(b), options);
}

ImageF ssim_error_map(const ImageF& ssim_map) {
  ADF_CHECK(ssim_map.channels == 1, "an SSIM map has one channel");
  ImageF out(ssim_map.width, ssim_map.height, 1);
  for (std::size_t i = 0; i < out.data.size(); ++i) out.data[i] = 1.0f - ssim_map.data[i];
  return out;
}

double mean_over_interior(const ImageF& map, int crop) {
  ADF_CHECK(map.channels == 1 && !map.data.empty(), "mean of an empty or multi-channel map");
  const bool can_crop = crop > 0 && map.width > 2 * crop && map.height > 2 * crop;
  const int c = can_crop ? crop : 0;
  double sum = 0.0;
  for (int y = c; y < map.height - c; ++y)
    for (int x = c; x < map.width - c; ++x) sum += static_cast<double>(map.at(x, y));
  return sum / (static_cast<double>(map.width - 2 * c) * (map.height - 2 * c));
}

}  // namespace adf::bake
