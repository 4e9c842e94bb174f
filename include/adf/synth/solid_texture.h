#pragma once
// Band-limited solid (3D) albedo textures: a base colour plus a sum of plane waves with random
// orientation, wavelength and colour. A surface point's albedo depends only on its position, so
// it is the same from every view, and the finest wavelength bounds the detail a view must resolve.
#include <Eigen/Core>
#include <vector>

#include "adf/synth/random.h"

namespace adf {

struct SolidWave {
  Eigen::Vector3f direction = Eigen::Vector3f::UnitX();  // unit
  float cycles_per_metre = 1.0f;
  float phase = 0.0f;                                     // radians
  Eigen::Vector3f amplitude = Eigen::Vector3f::Zero();    // per RGB channel
};

struct SolidTexture {
  Eigen::Vector3f base = Eigen::Vector3f::Constant(0.5f);
  std::vector<SolidWave> waves;

  // Albedo in [min_albedo, max_albedo] (guaranteed by construction, no clamping).
  Eigen::Vector3f albedo(const Eigen::Vector3f& x_world) const;
};

struct SolidTextureOptions {
  float min_wavelength = 0.1f;  // metres: the finest detail
  float max_wavelength = 1.0f;
  int num_waves = 8;
};

constexpr float kMinAlbedo = 0.05f;
constexpr float kMaxAlbedo = 0.95f;

// Wavelengths log-uniform in [min, max], random directions and colours, a random saturated base
// colour; amplitudes are scaled so the albedo stays within [kMinAlbedo, kMaxAlbedo].
SolidTexture random_solid_texture(SynthRng& rng, const SolidTextureOptions& options);

}  // namespace adf
