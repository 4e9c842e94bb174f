#include "adf/synth/solid_texture.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace adf {
namespace {

// HSV (h in [0, 1)) to RGB.
Eigen::Vector3f hsv_to_rgb(double h, double s, double v) {
  const double h6 = h * 6.0;
  const int sector = static_cast<int>(h6) % 6;
  const double f = h6 - std::floor(h6);
  const double p = v * (1.0 - s), q = v * (1.0 - s * f), t = v * (1.0 - s * (1.0 - f));
  Eigen::Vector3d rgb;
  switch (sector) {
    case 0: rgb = {v, t, p}; break;
    case 1: rgb = {q, v, p}; break;
    case 2: rgb = {p, v, t}; break;
    case 3: rgb = {p, q, v}; break;
    case 4: rgb = {t, p, v}; break;
    default: rgb = {v, p, q}; break;
  }
  return rgb.cast<float>();
}

}  // namespace

Eigen::Vector3f SolidTexture::albedo(const Eigen::Vector3f& x_world) const {
  constexpr float two_pi = 2.0f * std::numbers::pi_v<float>;
  Eigen::Vector3f c = base;
  for (const SolidWave& w : waves) c += w.amplitude * std::sin(two_pi * w.cycles_per_metre * w.direction.dot(x_world) + w.phase);
  return c;
}

SolidTexture random_solid_texture(SynthRng& rng, const SolidTextureOptions& options) {
  SolidTexture texture;
  // Mid-range base colour so the waves have room to swing both ways.
  texture.base = hsv_to_rgb(rng.uniform(), rng.uniform(0.25, 0.65), rng.uniform(0.45, 0.7));
  const double log_min = std::log(static_cast<double>(options.min_wavelength));
  const double log_max = std::log(static_cast<double>(options.max_wavelength));
  Eigen::Vector3f total_amplitude = Eigen::Vector3f::Zero();
  for (int k = 0; k < options.num_waves; ++k) {
    SolidWave w;
    double x, y, z;
    rng.unit_vector(x, y, z);
    w.direction = Eigen::Vector3d(x, y, z).cast<float>();
    w.cycles_per_metre = static_cast<float>(1.0 / std::exp(rng.uniform(log_min, log_max)));
    w.phase = static_cast<float>(rng.uniform(0.0, 2.0 * std::numbers::pi));
    // A colour direction: brightness plus a random chroma, so waves vary both.
    const Eigen::Vector3f chroma = hsv_to_rgb(rng.uniform(), 1.0, 1.0) - Eigen::Vector3f::Constant(0.5f);
    w.amplitude = (Eigen::Vector3f::Constant(static_cast<float>(rng.uniform(-0.6, 0.6))) + chroma) *
                  static_cast<float>(rng.uniform(0.5, 1.0));
    total_amplitude += w.amplitude.cwiseAbs();
    texture.waves.push_back(w);
  }
  // Scale each channel so that base +- sum |amplitude| stays inside [kMinAlbedo, kMaxAlbedo].
  for (int c = 0; c < 3; ++c) {
    const float room = std::min(texture.base[c] - kMinAlbedo, kMaxAlbedo - texture.base[c]);
    const float scale = total_amplitude[c] > 0.0f ? room / total_amplitude[c] : 0.0f;
    for (SolidWave& w : texture.waves) w.amplitude[c] *= scale;
  }
  return texture;
}

}  // namespace adf
