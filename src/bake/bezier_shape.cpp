#include "adf/bake/bezier_shape.h"

#include <cmath>
#include <numbers>
#include <string>

#include "adf/core/error.h"

namespace adf::bake {
namespace {

double uniform(Pcg32& rng, double lo, double hi) { return lo + (hi - lo) * rng.next_double(); }

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw_input_error("BezierShapeOptions", field, what);
}

}  // namespace

Eigen::Vector2d BezierShape::evaluate(int segment, double t) const {
  const int n = num_segments();
  ADF_CHECK(n > 0 && segment >= 0 && segment < n, "Bezier segment index");
  const Eigen::Vector2d& p0 = points[3 * segment];
  const Eigen::Vector2d& p1 = points[3 * segment + 1];
  const Eigen::Vector2d& p2 = points[3 * segment + 2];
  const Eigen::Vector2d& p3 = points[(3 * segment + 3) % (3 * n)];
  const double s = 1.0 - t;
  return s * s * s * p0 + 3.0 * s * s * t * p1 + 3.0 * s * t * t * p2 + t * t * t * p3;
}

std::vector<Eigen::Vector2d> BezierShape::flatten(int steps_per_segment) const {
  ADF_CHECK(steps_per_segment >= 1, "flatten needs at least one step per segment");
  std::vector<Eigen::Vector2d> polygon;
  polygon.reserve(static_cast<std::size_t>(num_segments()) * steps_per_segment);
  for (int s = 0; s < num_segments(); ++s)
    for (int k = 0; k < steps_per_segment; ++k)
      polygon.push_back(evaluate(s, static_cast<double>(k) / steps_per_segment));
  return polygon;
}

void BezierShapeOptions::check() const {
  require(min_segments >= 3 && max_segments >= min_segments && max_segments <= 64, "min_segments, max_segments",
          "expected 3 <= min_segments <= max_segments <= 64, got " + std::to_string(min_segments) + ", " +
              std::to_string(max_segments));
  require(radius_jitter >= 0.0 && radius_jitter < 1.0, "radius_jitter",
          "expected a fraction in [0, 1), got " + std::to_string(radius_jitter));
  require(angle_jitter >= 0.0 && angle_jitter < 0.5, "angle_jitter",
          "expected a fraction of the angular step in [0, 0.5), got " + std::to_string(angle_jitter));
  require(min_handle > 0.0 && max_handle >= min_handle && max_handle <= 2.0, "min_handle, max_handle",
          "expected 0 < min_handle <= max_handle <= 2");
}

BezierShape random_bezier_shape(Pcg32& rng, const Eigen::Vector2d& centre, double mean_radius,
                                const BezierShapeOptions& options) {
  options.check();
  ADF_CHECK(mean_radius > 0.0, "Bezier shape radius must be positive");
  const int n = options.min_segments +
                static_cast<int>(rng.next_below(static_cast<std::uint32_t>(options.max_segments - options.min_segments + 1)));
  const double step = 2.0 * std::numbers::pi / n;
  const double circle_handle = 4.0 / 3.0 * std::tan(std::numbers::pi / (2.0 * n));
  std::vector<Eigen::Vector2d> anchor(n), tangent(n);
  std::vector<double> handle(n);
  for (int k = 0; k < n; ++k) {
    const double angle = step * (k + uniform(rng, -options.angle_jitter, options.angle_jitter));
    const double radius = mean_radius * uniform(rng, 1.0 - options.radius_jitter, 1.0 + options.radius_jitter);
    anchor[k] = centre + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    tangent[k] = Eigen::Vector2d(-std::sin(angle), std::cos(angle));
    handle[k] = radius * circle_handle * uniform(rng, options.min_handle, options.max_handle);
  }
  BezierShape shape;
  shape.points.reserve(3 * static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const int next = (k + 1) % n;
    shape.points.push_back(anchor[k]);
    shape.points.push_back(anchor[k] + handle[k] * tangent[k]);
    shape.points.push_back(anchor[next] - handle[next] * tangent[next]);
  }
  return shape;
}

}  // namespace adf::bake
