#pragma once
// Options of `adf synth`: an exact-truth synthetic scene (a textured room with objects, rendered
// with known cameras) for tests and the README's quick start.
#include <cstdint>

#include <string>

namespace adf {

struct SynthOptions {
  int views = 64;
  int width = 400;
  int height = 300;
  int samples = 16;            // anti-aliasing samples per pixel (stratified, jittered)
  std::uint64_t seed = 1;      // the scene, the camera path and the pixel jitter
  double fov_x_deg = 60.0;     // horizontal field of view of the pinhole cameras
  bool shadows = true;         // hard shadows of the point light (Embree occlusion rays)
  // "room": objects in a 9 x 8 x 3.2 m room (the default: a bounded scene). "unbounded":
  // objects on open ground with buildings 10-30 m away and surroundings 40 m away, what a
  // capture outdoors or in a large hall holds beyond its region of interest.
  std::string layout = "room";
  // "waves": 8 plane waves a material, band-limited for the farthest view (the default).
  // "noise": fractal value noise down to 6 px at 1 m, mip-mapped by the renderer (solid_texture.h):
  // irregular, multi-scale detail like real surfaces, which feature matching (adf pose) needs.
  std::string texture = "waves";

  // Throws InputError ("synth options: <field>: <what>") when a value is out of range.
  void check() const;
};

}  // namespace adf
