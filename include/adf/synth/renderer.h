#pragma once
// Renders a view of the synthetic scene: view-independent shading (albedo * (ambient +
// diffuse of the point light, with hard shadows)) so that a surface point has the same colour in
// every view, anti-aliased with stratified jittered samples; and the exact z-depth of the ray
// through every pixel centre.
#include <cstdint>

#include "adf/core/image.h"
#include "adf/geometry/embree_scene.h"
#include "adf/synth/synth_scene.h"

namespace adf {

struct RenderedView {
  Image8 image;    // 8-bit RGB, the mean of the samples' colours in [0.02, 0.98]
  ImageF depth_z;  // 1 channel "Z": camera-frame z of the first hit through each pixel centre
};

struct RenderOptions {
  int samples = 16;        // per pixel, Latin-hypercube stratified in x and y with jitter
  std::uint64_t seed = 1;  // the jitter is a hash of (seed, view, pixel): thread-count independent
  bool shadows = true;
};

// The colour of the surface point hit by `hit` on ray (origin, direction): the shading model
// above, before anti-aliasing. Depends only on the point, not on the ray (for closed objects
// seen from outside and the room seen from inside).
// footprint_per_metre: a pixel's size per metre of distance (1 / focal length in pixels) for the
// noise textures' mip-mapping (solid_texture.h); 0: none.
Eigen::Vector3f shade_point(const SynthScene& scene, const EmbreeScene& embree, const Eigen::Vector3f& origin,
                            const Eigen::Vector3f& direction, const Hit& hit, bool shadows,
                            float footprint_per_metre = 0.0f);

// `embree` must be built from scene.mesh. Every pixel must hit the room (ADF_CHECK).
RenderedView render_view(const SynthScene& scene, const EmbreeScene& embree, int view_index,
                         const RenderOptions& options);

}  // namespace adf
