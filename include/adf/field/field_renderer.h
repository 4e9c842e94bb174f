#pragma once
// Rendering the field by occupancy-grid ray marching (the reference path of every later
// renderer). Per ray: colour, opacity, midpoint depth (cumulative weight 0.5, ADFactory eq. 6),
// the 0.1 / 0.9 weight quantiles (M_conf, eq. 12-13) and the expected depth (eq. 5).
//
// Rays are marched wavefront style (wavefront.h): every live ray of a pool of ray slots marches
// its next segment of samples, the network evaluates them all in one batch, and rays whose
// transmittance fell below 1e-4 (or that left the scene) retire, their slot taken by the next
// ray. Each ray keeps its samples so that the quantiles are computed exactly from its full
// weight distribution.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "adf/core/image.h"
#include "adf/core/rays.h"
#include "adf/field/render_model.h"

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
  // Samples per ray in a wavefront round: the first round's, and the most of any later one
  // (round_size.h). 16, measured (adf_render_bench, 5-minute synth model): rays need ~23 samples
  // to terminate; rounds of 32 evaluated 37.7 per ray, of 16 29.4, and 1.3x the rays/s; rounds
  // of 8 evaluate fewer (25.6) but per-round costs then outweigh them.
  int segment_samples = 16;
  int tile_rays = 256;              // ray slots of a wavefront pool (rays marched at once)
  // Deferred colour (wavefront.h's SampleBatch): per ray, samples whose weights sum to at most this are left
  // black instead of running the colour MLP on them, so a pixel's colour differs from the
  // all-colour render by at most this per channel (1e-3: a quarter of an 8-bit level). Depth,
  // opacity and the quantiles do not depend on it. 0 colours every sample.
  float color_weight_budget = 1e-3f;
};

// Renders arbitrary rays (working frame). Thread-parallel over tiles; deterministic.
void render_rays(const RenderModel& model, const std::vector<Ray>& rays, std::vector<RenderedRay>& out,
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

RenderedView render_view(const RenderModel& model, const Camera& camera, const Rigid3d& cam_from_world,
                         const FieldRenderOptions& options = {});

// PSNR (dB) of an 8-bit render against a reference image of the same size.
double psnr(const Image8& a, const Image8& b);

}  // namespace adf::field
