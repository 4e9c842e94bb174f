#pragma once
// Rendering the field by occupancy-grid ray marching (the reference path of every later
// renderer). Per ray: colour, opacity, midpoint depth (cumulative weight 0.5, ADFactory eq. 6),
// the 0.1 / 0.9 weight quantiles (M_conf, eq. 12-13) and the expected depth (eq. 5).
//
// Rays are processed a tile at a time, wavefront style: every live ray of the tile marches its
// next segment of samples, the network evaluates them all in one batch, and rays whose
// transmittance fell below 1e-4 (or that left the scene) retire. Each ray keeps its samples so
// that the quantiles are computed exactly from its full weight distribution.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "adf/core/image.h"
#include "adf/core/rays.h"
#include "adf/field/model.h"

namespace adf::field {

struct RenderedRay {
  Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
  float opacity = 0.0f;
  float t_mid = 0.0f;       // midpoint distance (working units); +inf when opacity < 0.5
  float t_low = 0.0f;       // cumulative weight 0.1
  float t_high = 0.0f;      // cumulative weight 0.9
  float t_expected = 0.0f;  // eq. 5
  int n_samples = 0;
};

struct FieldRenderOptions {
  float transmittance_min = 1e-4f;  // early termination
  int segment_samples = 32;         // samples per ray in a wavefront round, at most (round_size.h)
  int tile_rays = 256;              // rays per wavefront tile
};

// One wavefront round's samples across the live rays of a tile (shared by every tile renderer):
// add() queues sample `slot` of ray `ray` (position in the working frame); evaluate() runs the
// network on all of them in one batch, scatters density and colour into the tile's per-ray
// sample slots (index ray * slots_per_ray + slot) and multiplies each ray's transmittance by
// exp(-sigma dt) of its new samples. Buffers are reused across rounds.
struct SampleBatch {
  std::vector<Eigen::Vector3f> pos, dir, rgb;
  std::vector<float> sigma;
  std::vector<int> ray, slot;

  void clear();
  void add(const float* position_work, const Eigen::Vector3f& direction, int ray_index, int slot_index);
  void evaluate(const Model& model, int slots_per_ray, const float* t_start, const float* t_end, float* sigma_out,
                float* rgb_out, float* transmittance);
};

// Renders arbitrary rays (working frame). Thread-parallel over tiles; deterministic.
void render_rays(const Model& model, const std::vector<Ray>& rays, std::vector<RenderedRay>& out,
                 const FieldRenderOptions& options = {});

// Per-pixel outputs of one camera view (pixel centres).
struct RenderedView {
  Image8 rgb;
  ImageF depth_z;     // midpoint z-depth, input world units (inf where no surface)
  ImageF opacity;
  ImageF t_low, t_high, t_mid;  // working-frame distances (for masks)
  std::vector<Ray> rays;        // the pixel-centre rays, row-major
};

// Fills view.rgb / depth_z / opacity / t_* (w x h) from per-pixel results of view.rays, the
// pixel-centre rays in row-major order. Shared by every renderer that produces a RenderedView.
void assemble_view(int w, int h, const std::vector<RenderedRay>& out, RenderedView& view);

RenderedView render_view(const Model& model, const Camera& camera, const Rigid3d& cam_from_world,
                         const FieldRenderOptions& options = {});

// PSNR (dB) of an 8-bit render against a reference image of the same size.
double psnr(const Image8& a, const Image8& b);

}  // namespace adf::field
