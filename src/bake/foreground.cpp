#include "adf/bake/foreground.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "adf/bake/polygon_raster.h"
#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::bake {
namespace {

double uniform(Pcg32& rng, double lo, double hi) { return lo + (hi - lo) * rng.next_double(); }

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw_input_error("ForegroundOptions", field, what);
}

std::uint8_t to_u8(float v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0f), 0L, 255L));
}

void blend(std::uint8_t* dst, const Eigen::Vector3f& colour, float alpha) {
  for (int c = 0; c < 3; ++c)
    dst[c] = to_u8(alpha * colour[c] + (1.0f - alpha) * (static_cast<float>(dst[c]) / 255.0f));
}

}  // namespace

void ForegroundOptions::check() const {
  shape.check();
  require(min_radius_frac > 0.0 && max_radius_frac >= min_radius_frac && max_radius_frac <= 1.0,
          "min_radius_frac, max_radius_frac", "expected 0 < min <= max <= 1 (fractions of the smaller image side)");
  require(centre_margin_frac >= 0.0 && centre_margin_frac < 0.5, "centre_margin_frac",
          "expected a fraction in [0, 0.5), got " + std::to_string(centre_margin_frac));
  require(max_rotation_deg >= 0.0 && max_rotation_deg <= 180.0, "max_rotation_deg",
          "expected 0..180 degrees, got " + std::to_string(max_rotation_deg));
  require(min_scale > 0.0 && max_scale >= min_scale && max_scale <= 10.0, "min_scale, max_scale",
          "expected 0 < min_scale <= max_scale <= 10");
  require(max_translation_frac >= 0.0 && max_translation_frac <= 1.0, "max_translation_frac",
          "expected a fraction in [0, 1], got " + std::to_string(max_translation_frac));
  require(max_perspective >= 0.0 && max_perspective < 0.5, "max_perspective",
          "expected [0, 0.5) so that the piece stays in front of the projective horizon, got " +
              std::to_string(max_perspective));
  require(flatten_steps >= 2 && flatten_steps <= 256, "flatten_steps",
          "expected 2..256 polygon vertices per segment, got " + std::to_string(flatten_steps));
  require(supersampling >= 1 && supersampling <= 16, "supersampling",
          "expected 1..16 sub-samples per axis, got " + std::to_string(supersampling));
}

Eigen::Vector2d Foreground::map_to_j(const Eigen::Vector2d& x_in_i) const {
  return (j_from_i * x_in_i.homogeneous()).hnormalized();
}

Eigen::Vector2d Foreground::map_to_i(const Eigen::Vector2d& x_in_j) const {
  return (j_from_i.inverse() * x_in_j.homogeneous()).hnormalized();
}

Eigen::Vector3f Foreground::colour_at(const Eigen::Vector2d& x_in_i) const {
  ADF_CHECK(texture.width > 0 && texture.height > 0, "foreground without a texture");
  const double sx = std::clamp(x_in_i.x() - texture_origin.x() - 0.5, 0.0, texture.width - 1.0);
  const double sy = std::clamp(x_in_i.y() - texture_origin.y() - 0.5, 0.0, texture.height - 1.0);
  const int x0 = static_cast<int>(sx), y0 = static_cast<int>(sy);
  const int x1 = std::min(x0 + 1, texture.width - 1), y1 = std::min(y0 + 1, texture.height - 1);
  const auto ax = static_cast<float>(sx - x0), ay = static_cast<float>(sy - y0);
  const Eigen::Vector3f top = (1.0f - ax) * texture.color(x0, y0) + ax * texture.color(x1, y0);
  const Eigen::Vector3f bottom = (1.0f - ax) * texture.color(x0, y1) + ax * texture.color(x1, y1);
  return (1.0f - ay) * top + ay * bottom;
}

Foreground make_foreground(Pcg32& rng, int image_w, int image_h, const Image8& texture_source,
                           const ForegroundOptions& options) {
  options.check();
  ADF_CHECK(image_w > 0 && image_h > 0, "foreground for an empty image");
  ADF_CHECK(texture_source.width > 0 && texture_source.height > 0, "foreground texture source is empty");
  const double min_dim = std::min(image_w, image_h);
  const double m = options.centre_margin_frac;

  Foreground fg;
  fg.image_width = image_w;
  fg.image_height = image_h;
  fg.supersampling = options.supersampling;
  // Draw order is part of the determinism contract: centre, radius, outline, motion, crop.
  fg.centre = {uniform(rng, m, 1.0 - m) * image_w, uniform(rng, m, 1.0 - m) * image_h};
  const double radius = uniform(rng, options.min_radius_frac, options.max_radius_frac) * min_dim;
  fg.shape = random_bezier_shape(rng, fg.centre, radius, options.shape);
  fg.polygon = fg.shape.flatten(options.flatten_steps);

  double r_max = 0.0;
  Eigen::Vector2d lo = fg.polygon[0], hi = fg.polygon[0];
  for (const auto& p : fg.polygon) {
    r_max = std::max(r_max, (p - fg.centre).norm());
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }

  const double theta = uniform(rng, -options.max_rotation_deg, options.max_rotation_deg) * std::numbers::pi / 180.0;
  const double s = uniform(rng, options.min_scale, options.max_scale);
  const double max_t = options.max_translation_frac * min_dim;
  const Eigen::Vector2d t(uniform(rng, -max_t, max_t), uniform(rng, -max_t, max_t));
  const double max_p = options.max_perspective / r_max;
  const Eigen::Vector2d p(uniform(rng, -max_p, max_p), uniform(rng, -max_p, max_p));
  Eigen::Matrix3d to_centre = Eigen::Matrix3d::Identity(), from_centre = Eigen::Matrix3d::Identity();
  to_centre.topRightCorner<2, 1>() = -fg.centre;
  from_centre.topRightCorner<2, 1>() = fg.centre + t;
  Eigen::Matrix3d similarity = Eigen::Matrix3d::Identity();
  similarity.topLeftCorner<2, 2>() << s * std::cos(theta), -s * std::sin(theta), s * std::sin(theta),
      s * std::cos(theta);
  Eigen::Matrix3d perspective = Eigen::Matrix3d::Identity();
  perspective.bottomLeftCorner<1, 2>() = p.transpose();
  fg.j_from_i = from_centre * similarity * perspective * to_centre;
  fg.tau = 1.0 / s;

  // Texture: the polygon's bounding box (+ 1 px), cropped from a random place of the source.
  fg.texture_origin = {static_cast<int>(std::floor(lo.x())) - 1, static_cast<int>(std::floor(lo.y())) - 1};
  const int tw = static_cast<int>(std::ceil(hi.x())) + 1 - fg.texture_origin.x() + 1;
  const int th = static_cast<int>(std::ceil(hi.y())) + 1 - fg.texture_origin.y() + 1;
  const int sw = texture_source.width, sh = texture_source.height;
  const int ox = sw > tw ? static_cast<int>(rng.next_below(static_cast<std::uint32_t>(sw - tw + 1))) : 0;
  const int oy = sh > th ? static_cast<int>(rng.next_below(static_cast<std::uint32_t>(sh - th + 1))) : 0;
  fg.texture = Image8(tw, th);
  for (int y = 0; y < th; ++y)
    for (int x = 0; x < tw; ++x) std::copy_n(texture_source.pixel((ox + x) % sw, (oy + y) % sh), 3, fg.texture.pixel(x, y));
  return fg;
}

ForegroundCoverage rasterize_foreground(const Foreground& fg) {
  ForegroundCoverage coverage;
  coverage.width = fg.image_width;
  coverage.height = fg.image_height;
  coverage.alpha_i = rasterize_polygon(fg.polygon, fg.image_width, fg.image_height, fg.supersampling);
  std::vector<Eigen::Vector2d> polygon_j(fg.polygon.size());
  for (std::size_t k = 0; k < fg.polygon.size(); ++k) {
    const Eigen::Vector3d x = fg.j_from_i * fg.polygon[k].homogeneous();
    ADF_CHECK(x.z() > 0.0, "foreground homography maps the piece across the horizon");
    polygon_j[k] = x.hnormalized();
  }
  coverage.alpha_j = rasterize_polygon(polygon_j, fg.image_width, fg.image_height, fg.supersampling);
  return coverage;
}

void composite_foreground(const Foreground& fg, const ForegroundCoverage& coverage, Image8& frame_i,
                          Image8& frame_j) {
  const int w = fg.image_width, h = fg.image_height;
  ADF_CHECK(coverage.width == w && coverage.height == h, "coverage of another piece");
  ADF_CHECK(frame_i.width == w && frame_i.height == h && frame_j.width == w && frame_j.height == h,
            "frames differ in size from the foreground's image");
  const Eigen::Matrix3d i_from_j = fg.j_from_i.inverse();
  parallel_for(0, h, 8, [&](std::int64_t y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t k = static_cast<std::size_t>(y) * w + x;
      const Eigen::Vector2d centre(x + 0.5, static_cast<double>(y) + 0.5);
      if (coverage.alpha_i[k] > 0.0f) blend(frame_i.pixel(x, static_cast<int>(y)), fg.colour_at(centre), coverage.alpha_i[k]);
      if (coverage.alpha_j[k] > 0.0f) {
        const Eigen::Vector3d x_in_i = i_from_j * centre.homogeneous();
        blend(frame_j.pixel(x, static_cast<int>(y)), fg.colour_at(x_in_i.hnormalized()), coverage.alpha_j[k]);
      }
    }
  });
}

namespace {

// True when pixel (x, y)'s flow target c + f (c its centre) lands on a frame-j pixel the piece
// covers (alpha_j > 0).
bool covers_target_in_j(const ForegroundCoverage& coverage, const FlowField& flow_i, int x, int y) {
  const int w = coverage.width, h = coverage.height;
  const std::size_t k = flow_i.index(x, y);
  const double qx = x + 0.5 + static_cast<double>(flow_i.uv[2 * k]);
  const double qy = y + 0.5 + static_cast<double>(flow_i.uv[2 * k + 1]);
  if (!(qx >= 0.0 && qx < w && qy >= 0.0 && qy < h)) return false;
  const std::size_t kj =
      static_cast<std::size_t>(qy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(qx);
  return coverage.alpha_j[kj] > 0.0f;
}

}  // namespace

void apply_foreground_flow(const Foreground& fg, const ForegroundCoverage& coverage, FlowField& flow_i,
                           std::span<float> tau_i, std::span<std::uint8_t> occluded_in_j) {
  const int w = fg.image_width, h = fg.image_height;
  ADF_CHECK(coverage.width == w && coverage.height == h, "coverage of another piece");
  ADF_CHECK(flow_i.width == w && flow_i.height == h, "flow differs in size from the foreground's image");
  ADF_CHECK(tau_i.empty() || tau_i.size() == flow_i.num_pixels(), "tau size differs from the flow's");
  ADF_CHECK(occluded_in_j.empty() || occluded_in_j.size() == flow_i.num_pixels(), "occlusion size differs from the flow's");
  flow_i.ensure_valid_mask();
  parallel_for(0, h, 8, [&](std::int64_t y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t k = static_cast<std::size_t>(y) * w + x;
      const float alpha = coverage.alpha_i[k];
      const Eigen::Vector2d c(x + 0.5, static_cast<double>(y) + 0.5);
      if (alpha >= 0.5f) {
        const Eigen::Vector2d target = fg.map_to_j(c);
        flow_i.uv[2 * k] = static_cast<float>(target.x() - c.x());
        flow_i.uv[2 * k + 1] = static_cast<float>(target.y() - c.y());
        const bool in_frame = target.x() >= 0.0 && target.x() < w && target.y() >= 0.0 && target.y() < h;
        flow_i.valid[k] = alpha == 1.0f && in_frame ? 1 : 0;
        if (!tau_i.empty()) tau_i[k] = static_cast<float>(fg.tau);
      } else if (alpha > 0.0f) {
        flow_i.valid[k] = 0;
      } else if (covers_target_in_j(coverage, flow_i, x, static_cast<int>(y))) {
        flow_i.valid[k] = 0;
        if (!occluded_in_j.empty()) occluded_in_j[k] = 1;
      }
    }
  });
}

}  // namespace adf::bake
