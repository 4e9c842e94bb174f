#pragma once
// Band-limited solid (3D) albedo textures: a base colour plus a sum of plane waves with random
// orientation, wavelength and colour, or plus fractal value noise (octaves of a smooth random
// lattice function, each twice as fine as the last, amplitudes ~ wavelength^0.35): the irregular,
// multi-scale detail of real surfaces that feature matchers (SIFT) need, where plane waves
// repeat. A surface point's albedo depends only on its position (and, for noise seen from far
// away, the pixel's footprint), so it is the same from every view, and the finest wavelength
// bounds the detail a view must resolve.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "adf/synth/random.h"

namespace adf {

struct SolidWave {
  Eigen::Vector3f direction = Eigen::Vector3f::UnitX();  // unit
  float cycles_per_metre = 1.0f;
  float phase = 0.0f;                                     // radians
  Eigen::Vector3f amplitude = Eigen::Vector3f::Zero();    // per RGB channel
};

// One octave of value noise: a random value in [-1, 1] at every lattice point of spacing
// 1 / cycles_per_metre, interpolated with the quintic fade (C2 across cells), times amplitude.
struct NoiseOctave {
  float cycles_per_metre = 1.0f;
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();  // of the lattice: no axis-aligned grain
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();       // lattice offset, metres
  Eigen::Vector3f amplitude = Eigen::Vector3f::Zero();    // per RGB channel
  std::uint64_t seed = 0;                                 // of the lattice values
};

struct SolidTexture {
  Eigen::Vector3f base = Eigen::Vector3f::Constant(0.5f);
  std::vector<SolidWave> waves;
  std::vector<NoiseOctave> octaves;

  // Albedo in [kMinAlbedo, kMaxAlbedo] (waves: by construction; noise: clamped beyond 3 sigma).
  // footprint_m > 0: the size of a pixel at x (metres); noise octaves finer than the pixel can
  // resolve fade out (kept whole at a wavelength >= 4 footprints, gone at <= 2: a renderer's
  // mip-mapping), so that far surfaces do not alias. Waves ignore it (their finest wavelength
  // is chosen for the farthest view instead).
  Eigen::Vector3f albedo(const Eigen::Vector3f& x_world, float footprint_m = 0.0f) const;
};

enum class TextureKind { Waves, Noise };

struct SolidTextureOptions {
  float min_wavelength = 0.1f;  // metres: the finest detail
  float max_wavelength = 1.0f;
  int num_waves = 8;            // Waves
  TextureKind kind = TextureKind::Waves;  // Noise: octaves from max_wavelength down to min_wavelength
};

constexpr float kMinAlbedo = 0.05f;
constexpr float kMaxAlbedo = 0.95f;

// Waves: wavelengths log-uniform in [min, max], random directions and colours. Noise: octaves of
// wavelength max, max / 2, ... down to min, random colours and lattice offsets. Both: a random
// saturated base colour; amplitudes are scaled so the albedo stays within [kMinAlbedo, kMaxAlbedo].
SolidTexture random_solid_texture(SynthRng& rng, const SolidTextureOptions& options);

}  // namespace adf
