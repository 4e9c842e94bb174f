#pragma once
// Options of `adf synth`: an exact-truth synthetic scene (a textured room with objects, rendered
// with known cameras) for tests and the README's quick start.
#include <cstdint>

namespace adf {

struct SynthOptions {
  int views = 64;
  int width = 400;
  int height = 300;
  int samples = 16;            // anti-aliasing samples per pixel (stratified, jittered)
  std::uint64_t seed = 1;      // the scene, the camera path and the pixel jitter
  double fov_x_deg = 60.0;     // horizontal field of view of the pinhole cameras
  bool shadows = true;         // hard shadows of the point light (Embree occlusion rays)

  // Throws InputError ("synth options: <field>: <what>") when a value is out of range.
  void check() const;
};

}  // namespace adf
