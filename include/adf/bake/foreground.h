#pragma once
// The synthetic dynamic foreground (paper Sec. 3.1, "Dynamic foreground"): a random closed
// Bezier-curve piece, textured with a crop of another photo, pasted over both frames and moved
// between them by a homography, so that its optical flow is known exactly.
//
// A point x (continuous pixel coordinates of frame i, pixel-centre convention) of the piece lands
// at H x in frame j (homogeneous, then dehomogenised): its flow is H x - x. H is a similarity
// about the shape's centre c, composed with a perspective change:
//   H = T(c + t) * [s R(theta), 0; 0, 1] * [I, 0; p^T, 1] * T(-c)
// with (ranges of ForegroundOptions, all uniform, min_dim = min(image_w, image_h))
//   theta in [-max_rotation_deg, max_rotation_deg], s in [min_scale, max_scale],
//   t per axis in [-1, 1] * max_translation_frac * min_dim,
//   p per axis in [-1, 1] * max_perspective / r_max (r_max: largest distance of the shape from c),
// so the projective denominator 1 + p . (x - c) stays within 1 +- 2 max_perspective over the
// shape. The piece's depth-change ratio is tau = 1 / s (a fronto-parallel piece that grows by s
// in the image has come closer by that factor; s in [0.9, 1.1] gives tau in [0.909, 1.111]).
// The shape: centre uniform in the image's central [m, 1 - m] part (m = centre_margin_frac),
// mean radius uniform in [min_radius_frac, max_radius_frac] * min_dim, random_bezier_shape()
// for the outline. What is rasterised is the flattened polygon (flatten_steps per segment);
// frame j's outline is that polygon mapped through H, exactly (H keeps lines straight).
#include <Eigen/Core>
#include <span>
#include <vector>

#include "adf/bake/bezier_shape.h"
#include "adf/bake/flow_field.h"
#include "adf/core/image.h"
#include "adf/core/random.h"

namespace adf::bake {

struct ForegroundOptions {
  BezierShapeOptions shape;
  double min_radius_frac = 0.08, max_radius_frac = 0.2;
  double centre_margin_frac = 0.2;
  double max_rotation_deg = 15.0;
  double min_scale = 0.9, max_scale = 1.1;
  double max_translation_frac = 0.08;
  double max_perspective = 0.1;
  int flatten_steps = 24;
  int supersampling = 4;  // S x S sub-samples per pixel for the anti-aliased alpha
  void check() const;
};

struct Foreground {
  int image_width = 0, image_height = 0;
  BezierShape shape;                     // frame i pixel coordinates
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> polygon;  // shape.flatten(flatten_steps), frame i
  Image8 texture;                        // covers the polygon's bounding box in frame i
  Eigen::Vector2i texture_origin = Eigen::Vector2i::Zero();  // frame i pixel of texture pixel (0, 0)
  Eigen::Matrix3d j_from_i = Eigen::Matrix3d::Identity();    // the homography H
  double tau = 1.0;
  int supersampling = 4;

  Eigen::Vector2d map_to_j(const Eigen::Vector2d& x_in_i) const;    // H x, dehomogenised
  Eigen::Vector2d map_to_i(const Eigen::Vector2d& x_in_j) const;    // H^-1 x
  // Bilinear texture colour in [0, 1] at a frame-i point (clamped at the texture's border).
  Eigen::Vector3f colour_at(const Eigen::Vector2d& x_in_i) const;
};

// texture_source: any non-empty photo; a random crop of it (wrapping around when it is smaller
// than the piece) textures the piece.
Foreground make_foreground(Pcg32& rng, int image_w, int image_h, const Image8& texture_source,
                           const ForegroundOptions& options = {});

struct ForegroundCoverage {
  int width = 0, height = 0;
  std::vector<float> alpha_i;  // anti-aliased coverage per pixel of frame i
  std::vector<float> alpha_j;  // and of frame j
};
ForegroundCoverage rasterize_foreground(const Foreground& foreground);

// out = alpha * piece + (1 - alpha) * background, in both frames (sizes must be the piece's).
// Frame i reads the texture at the pixel centre, frame j at H^-1 of its pixel centre.
void composite_foreground(const Foreground& foreground, const ForegroundCoverage& coverage, Image8& frame_i,
                          Image8& frame_j);

// Writes the piece into frame i's flow (a valid mask is added when absent) and, when tau_i is
// not empty (size: pixels of frame i), into its depth-change ratio:
//  - alpha_i >= 0.5: flow = H c - c at the pixel centre c, tau = the piece's; valid only when
//    the pixel is fully covered (alpha_i = 1) and H c lies in frame j's [0, W) x [0, H);
//  - 0 < alpha_i < 0.5: the background flow stays, invalid (the pixel's colour is mixed);
//  - alpha_i = 0: background; a pixel whose flow target c + f lands on a frame-j pixel the
//    piece covers (alpha_j > 0) is occluded there: it becomes invalid and, when occluded_in_j is
//    not empty (size: pixels of frame i), gets a 1 there (valid before or not; other entries
//    are left as they are).
// Apply pieces in compositing order (the last one is on top).
void apply_foreground_flow(const Foreground& foreground, const ForegroundCoverage& coverage, FlowField& flow_i,
                           std::span<float> tau_i = {}, std::span<std::uint8_t> occluded_in_j = {});

}  // namespace adf::bake
