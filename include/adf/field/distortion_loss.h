#pragma once
// Distortion loss of mip-NeRF 360 (Barron et al. 2022, eq. 15) over normalised ray distances s:
//
//   L = sum_{i,j} w_i w_j |sm_i - sm_j| + 1/3 sum_i w_i^2 (s_end_i - s_start_i),
//   sm_i = (s_start_i + s_end_i) / 2,
//
// in O(n) with prefix sums of w and w * sm (the intervals must be sorted and disjoint, as the
// ray marcher emits them). The gradient w.r.t. the weights is
//   dL/dw_k = 2 sum_j w_j |sm_k - sm_j| + 2/3 w_k (s_end_k - s_start_k);
// to reach sigma, pass it to composite_ray_backward's dl_dweights_extra or to
// weights_backward_to_sigma (volume_render.h).
//
// Normalised distance: s(t) = t / 2 for t <= 1, 1 - 1 / (2 t) beyond. It maps [0, inf) onto
// [0, 1), is C^1 at t = 1, and is the contraction's radial profile (|contract(t d)| / 2 for a
// ray from the origin along an axis): inside the unit region distances count linearly, in the
// background like disparity, so a far floater is not penalised by its huge working-frame
// extent.
#include <type_traits>

namespace adf::field {

template <typename S>
S normalized_ray_distance(S t_ray) {
  return t_ray <= S(1) ? S(0.5) * t_ray : S(1) - S(0.5) / t_ray;
}

// s_start/s_end (n each) from t_start/t_end.
template <typename S>
void normalize_intervals(int n, const S* t_start, const S* t_end, S* s_start, S* s_end) {
  for (int i = 0; i < n; ++i) {
    s_start[i] = normalized_ray_distance(t_start[i]);
    s_end[i] = normalized_ray_distance(t_end[i]);
  }
}

template <typename S>
S distortion_loss(int n, const S* weights, const S* s_start, const S* s_end);

// Adds scale * dL/dw_i to dl_dweights[i] (n values).
template <typename S>
void distortion_loss_backward(int n, const S* weights, const S* s_start, const S* s_end,
                              std::type_identity_t<S> scale, S* dl_dweights);

// The O(n^2) double sum, for tests.
template <typename S>
S distortion_loss_reference(int n, const S* weights, const S* s_start, const S* s_end);

}  // namespace adf::field
