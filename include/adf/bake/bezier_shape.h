#pragma once
// Closed shapes made of cubic Bezier segments, for the synthetic dynamic foreground.
#include <Eigen/Core>
#include <vector>

#include "adf/core/random.h"

namespace adf::bake {

// A closed chain of n cubic segments: segment s has control points
// points[3s], points[3s + 1], points[3s + 2], points[(3s + 3) mod 3n].
struct BezierShape {
  std::vector<Eigen::Vector2d> points;

  int num_segments() const { return static_cast<int>(points.size() / 3); }
  Eigen::Vector2d evaluate(int segment, double t) const;  // t in [0, 1]
  // The polygon through `steps_per_segment` points per segment (the segment starts), closed
  // implicitly (the last vertex connects to the first).
  std::vector<Eigen::Vector2d> flatten(int steps_per_segment) const;
};

struct BezierShapeOptions {
  int min_segments = 4, max_segments = 8;  // number of segments, uniform in [min, max]
  double radius_jitter = 0.35;             // anchor radius = mean radius * U[1 - j, 1 + j]
  double angle_jitter = 0.3;               // anchor angle offset, U[-j, j] of the angular step
  double min_handle = 0.6, max_handle = 1.2;  // tangent handle length, times the circle's
  void check() const;
};

// A random star-shaped smooth closed curve around `centre`: anchors at increasing angles
// 2 pi k / n (+ jitter) with a random radius profile, C1-continuous tangent handles
// perpendicular to the radius (the circle approximation 4/3 tan(pi / 2n) r, times
// U[min_handle, max_handle]). Draws from rng in a fixed order (deterministic per seed).
BezierShape random_bezier_shape(Pcg32& rng, const Eigen::Vector2d& centre, double mean_radius,
                                const BezierShapeOptions& options = {});

}  // namespace adf::bake
