#pragma once
// Quantiles of a ray's weight distribution and the ADFactory metrics built on them.
//
//  - weight_quantile(q): the ray distance where the cumulative weight reaches q.
//    q = 0.5 is the midpoint depth (eq. 6); q = 0.1 / 0.9 give t_l / t_h of M_conf (eq. 12-13).
//  - weight_before(t): the weight in front of distance t: AO / AO_occ (eq. 9, eq. occ).
//  - field_confidence(): M_conf = (t_h - t_l) / (t_h + t_l) (eq. 12).
//
// Interpolation inside a sample interval [t_i, t_i + dt_i): the density is taken as constant
// there (the compositor's own model), so the cumulative weight is exactly
//   C(t) = C_{i-1} + T_i (1 - (1 - alpha_i)^((t - t_i) / dt_i)),  alpha_i = w_i / T_i,
// with T_i = 1 - C_{i-1} (gaps between samples carry no density). Quantiles invert it with
// log1p; a nearly transparent interval reduces to linear interpolation, a fully opaque one puts
// all its weight at t_i. Inputs are the weights of composite_ray (volume_render.h).
//
// "None": a quantile the total weight never reaches is +infinity (kNoSurface); M_conf is then
// +infinity too, so a test `m_conf < threshold` rejects the ray.
#include <limits>
#include <type_traits>

namespace adf::field {

template <typename S>
inline constexpr S kNoSurface = std::numeric_limits<S>::infinity();

template <typename S>
S weight_quantile(int n, const S* weights, const S* t_start, const S* t_end,
                  std::type_identity_t<S> q);

template <typename S>
S midpoint_depth(int n, const S* weights, const S* t_start, const S* t_end) {
  return weight_quantile(n, weights, t_start, t_end, S(0.5));
}

template <typename S>
S weight_before(int n, const S* weights, const S* t_start, const S* t_end,
                std::type_identity_t<S> t_ray);

// M_conf with th_low / th_high (0.1 / 0.9 in the paper).
template <typename S>
S field_confidence(int n, const S* weights, const S* t_start, const S* t_end,
                   std::type_identity_t<S> q_low = S(0.1), std::type_identity_t<S> q_high = S(0.9));

}  // namespace adf::field
