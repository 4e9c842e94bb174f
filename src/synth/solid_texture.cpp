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

// A lattice point's value in [-1, 1].
float lattice_value(std::uint64_t seed, std::int64_t x, std::int64_t y, std::int64_t z) {
  const std::uint64_t h = hash_combine(hash_combine(hash_combine(seed, static_cast<std::uint64_t>(x)),
                                                    static_cast<std::uint64_t>(y)),
                                       static_cast<std::uint64_t>(z));
  return static_cast<float>(static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0);
}

float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

// Value noise in [-1, 1] at x (lattice units).
float value_noise(std::uint64_t seed, const Eigen::Vector3f& x) {
  const Eigen::Vector3f f(std::floor(x.x()), std::floor(x.y()), std::floor(x.z()));
  const Eigen::Vector3f t = x - f;
  const auto ix = static_cast<std::int64_t>(f.x()), iy = static_cast<std::int64_t>(f.y()),
             iz = static_cast<std::int64_t>(f.z());
  const float u = fade(t.x()), v = fade(t.y()), w = fade(t.z());
  float c[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      const float a = lattice_value(seed, ix, iy + dy, iz + dz), b = lattice_value(seed, ix + 1, iy + dy, iz + dz);
      c[dz][dy] = a + u * (b - a);
    }
  const float c0 = c[0][0] + v * (c[0][1] - c[0][0]), c1 = c[1][0] + v * (c[1][1] - c[1][0]);
  return c0 + w * (c1 - c0);
}

// Brightness plus a random chroma, so that waves and octaves vary both.
Eigen::Vector3f random_colour_direction(SynthRng& rng) {
  const Eigen::Vector3f chroma = hsv_to_rgb(rng.uniform(), 1.0, 1.0) - Eigen::Vector3f::Constant(0.5f);
  return Eigen::Vector3f::Constant(static_cast<float>(rng.uniform(-0.6, 0.6))) + chroma;
}

}  // namespace

Eigen::Vector3f SolidTexture::albedo(const Eigen::Vector3f& x_world, float footprint_m) const {
  constexpr float two_pi = 2.0f * std::numbers::pi_v<float>;
  Eigen::Vector3f c = base;
  for (const SolidWave& w : waves) c += w.amplitude * std::sin(two_pi * w.cycles_per_metre * w.direction.dot(x_world) + w.phase);
  for (const NoiseOctave& o : octaves) {
    // Wavelength in footprints; the octave fades out between 4 and 2 (the Nyquist limit).
    const float weight = footprint_m > 0.0f ? std::clamp(0.5f / (o.cycles_per_metre * footprint_m) - 1.0f, 0.0f, 1.0f) : 1.0f;
    if (weight > 0.0f)
      c += (weight * value_noise(o.seed, (o.rotation * x_world + o.offset) * o.cycles_per_metre)) * o.amplitude;
  }
  if (!octaves.empty()) c = c.cwiseMax(kMinAlbedo).cwiseMin(kMaxAlbedo);  // the 3-sigma range (below)
  return c;
}

SolidTexture random_solid_texture(SynthRng& rng, const SolidTextureOptions& options) {
  SolidTexture texture;
  // Mid-range base colour so the waves have room to swing both ways.
  texture.base = hsv_to_rgb(rng.uniform(), rng.uniform(0.25, 0.65), rng.uniform(0.45, 0.7));
  const double log_min = std::log(static_cast<double>(options.min_wavelength));
  const double log_max = std::log(static_cast<double>(options.max_wavelength));
  Eigen::Vector3f total_amplitude = Eigen::Vector3f::Zero();
  if (options.kind == TextureKind::Noise) {
    // Octaves from the coarsest wavelength down to the finest, amplitude ~ wavelength^0.35 (a
    // flat spectrum: fine detail as strong as real surfaces'). The octaves' sum is scaled to the
    // range by its spread, not its worst case (which random signs never reach: ~10x less
    // contrast), and clamped (albedo).
    Eigen::Vector3f sum_squares = Eigen::Vector3f::Zero();
    for (double wavelength = static_cast<double>(options.max_wavelength);
         wavelength >= 0.999 * static_cast<double>(options.min_wavelength); wavelength *= 0.5) {
      NoiseOctave o;
      o.cycles_per_metre = static_cast<float>(1.0 / wavelength);
      o.offset = Eigen::Vector3d(rng.uniform(0.0, 100.0), rng.uniform(0.0, 100.0), rng.uniform(0.0, 100.0)).cast<float>();
      Eigen::Quaterniond q(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      o.rotation = (q.norm() > 1e-6 ? q.normalized() : Eigen::Quaterniond::Identity()).toRotationMatrix().cast<float>();
      o.seed = rng.next();
      const Eigen::Vector3f colour = random_colour_direction(rng);
      o.amplitude = colour * static_cast<float>(std::pow(wavelength / static_cast<double>(options.max_wavelength), 0.35));
      sum_squares += o.amplitude.cwiseAbs2();
      texture.octaves.push_back(o);
    }
    // 3 standard deviations of the sum: value noise spreads with sigma ~0.3 per unit amplitude.
    total_amplitude = 0.9f * sum_squares.cwiseSqrt();
  }
  for (int k = 0; options.kind == TextureKind::Waves && k < options.num_waves; ++k) {
    SolidWave w;
    double x, y, z;
    rng.unit_vector(x, y, z);
    w.direction = Eigen::Vector3d(x, y, z).cast<float>();
    w.cycles_per_metre = static_cast<float>(1.0 / std::exp(rng.uniform(log_min, log_max)));
    w.phase = static_cast<float>(rng.uniform(0.0, 2.0 * std::numbers::pi));
    // Chroma, strength, then brightness: the draw order of the scenes made so far.
    const Eigen::Vector3f chroma = hsv_to_rgb(rng.uniform(), 1.0, 1.0) - Eigen::Vector3f::Constant(0.5f);
    const auto strength = static_cast<float>(rng.uniform(0.5, 1.0));
    const Eigen::Vector3f colour = Eigen::Vector3f::Constant(static_cast<float>(rng.uniform(-0.6, 0.6))) + chroma;
    w.amplitude = colour * strength;
    total_amplitude += w.amplitude.cwiseAbs();
    texture.waves.push_back(w);
  }
  // Scale each channel so that base +- sum |amplitude| stays inside [kMinAlbedo, kMaxAlbedo].
  for (int c = 0; c < 3; ++c) {
    const float room = std::min(texture.base[c] - kMinAlbedo, kMaxAlbedo - texture.base[c]);
    const float scale = total_amplitude[c] > 0.0f ? room / total_amplitude[c] : 0.0f;
    for (SolidWave& w : texture.waves) w.amplitude[c] *= scale;
    for (NoiseOctave& o : texture.octaves) o.amplitude[c] *= scale;
  }
  return texture;
}

}  // namespace adf
