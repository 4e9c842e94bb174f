#pragma once
// Sparse-point depth loss: a ray through the projection of a sparse point (COLMAP's
// triangulated features, at distance t_point along the ray) pays for the weight it puts away
// from the point:
//
//   L = sum_i w_i rho(r_i),  r_i = (tm_i - t_point) / t_point,  rho(r) = r^2 / (r^2 + s^2),
//   tm_i = (t_start_i + t_end_i) / 2,  s = kPointDepthTolerance,
//
// so dL/dw_i = rho(r_i). Relative, so near and far points count alike (a far point's depth is
// also triangulated less precisely); bounded (rho < 1), so a wrong point costs at most the
// weight of the surface it contradicts, while weight well in front of the point (a floater
// painted close to a training camera) or behind it (a textureless floor pushed into the
// background) costs about its whole mass. As DS-NeRF (Deng et al. 2022), sparse depth fights
// the geometry a radiance field invents where few views constrain it.
namespace adf::field {

// Relative depth within which weight is (quadratically) cheap: 5% of the point's distance.
inline constexpr float kPointDepthTolerance = 0.05f;

// rho of the sample whose interval has midpoint t_mid.
template <typename S>
S point_depth_cost(S t_mid, S t_point) {
  const S r = (t_mid - t_point) / t_point;
  const S tolerance = S(kPointDepthTolerance);
  return r * r / (r * r + tolerance * tolerance);
}

// L for n samples with weights w (intervals [t_start_i, t_end_i]).
template <typename S>
S point_depth_loss(int n, const S* weights, const S* t_start, const S* t_end, S t_point) {
  S sum = 0;
  for (int i = 0; i < n; ++i) sum += weights[i] * point_depth_cost(S(0.5) * (t_start[i] + t_end[i]), t_point);
  return sum;
}

// Adds scale * dL/dw_i to dl_dweights[i] (n values); pass them to composite_ray_backward's
// dl_dweights_extra (volume_render.h), as the distortion loss does.
template <typename S>
void point_depth_loss_backward(int n, const S* t_start, const S* t_end, S t_point, S scale, S* dl_dweights) {
  for (int i = 0; i < n; ++i) dl_dweights[i] += scale * point_depth_cost(S(0.5) * (t_start[i] + t_end[i]), t_point);
}

}  // namespace adf::field
