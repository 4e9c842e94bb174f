#pragma once
// Volume rendering of one ray from per-sample densities and colours (ADFactory eq. 2-5):
//
//   a_i = sigma_i (t_end_i - t_start_i),  T_i = exp(-sum_{j<i} a_j),  w_i = (1 - exp(-a_i)) T_i
//   rgb = sum_i w_i c_i + T_N * background,   opacity = 1 - T_N = sum_i w_i,
//   depth_expected = sum_i w_i (t_start_i + t_end_i) / 2                              (eq. 5)
//
// Samples are sorted by t and disjoint; gaps between them (skipped empty space) have zero
// density. Early termination: samples from the first one whose T_i < transmittance_min on are
// ignored (weight 0, zero gradient); T_N is the transmittance after the last used sample and
// the outputs and gradients are exact for that truncated sum.
//
// Backward (O(n), no cancellation): with g_i = dL/dw_i,
//   dL/da_i = T_{i+1} g_i - sum_{k>i} w_k g_k - T_N dL/dT_N
// T_{i+1} is recomputed from the prefix sums of a (not from T_i - w_i) and the suffix sum is
// accumulated backwards. Scalar: float (training) or double (tests).
#include <Eigen/Core>

#include <type_traits>

namespace adf::field {

template <typename S>
struct RayComposite {
  Eigen::Matrix<S, 3, 1> rgb = Eigen::Matrix<S, 3, 1>::Zero();
  S opacity = 0;         // sum of weights = 1 - transmittance
  S depth_expected = 0;  // eq. 5 (0 when opacity is 0)
  S transmittance = 1;   // T_N
  int n_used = 0;        // samples before early termination
};

template <typename S>
struct RayCompositeGrad {  // dL/d(outputs)
  Eigen::Matrix<S, 3, 1> rgb = Eigen::Matrix<S, 3, 1>::Zero();
  S opacity = 0;
  S depth_expected = 0;
};

// rgb: 3 per sample. weights_out: n values (required; 0 beyond n_used).
template <typename S>
RayComposite<S> composite_ray(int n, const S* sigma, const S* rgb, const S* t_start,
                              const S* t_end,
                              const std::type_identity_t<Eigen::Matrix<S, 3, 1>>& background,
                              std::type_identity_t<S> transmittance_min, S* weights_out);

// Gradients of L(rgb, opacity, depth_expected) w.r.t. sigma and the sample colours. `weights`
// and `forward` come from composite_ray with the same inputs. dl_dweights_extra (nullable): a
// further dL/dw_i from other losses on the weights (distortion_loss.h), folded into the same
// pass. Writes n values to dl_dsigma and 3n to dl_drgb (zeros beyond n_used).
template <typename S>
void composite_ray_backward(int n, const S* sigma, const S* rgb, const S* t_start,
                            const S* t_end,
                            const std::type_identity_t<Eigen::Matrix<S, 3, 1>>& background,
                            const S* weights, const RayComposite<S>& forward,
                            const RayCompositeGrad<S>& grad,
                            const std::type_identity_t<S>* dl_dweights_extra,
                            S* dl_dsigma, S* dl_drgb);

// The chain rule from the weights (and the final transmittance) to the densities, for the
// first n_used samples: dl_dsigma[i] = (t_end_i - t_start_i) dL/da_i as above. Writes n_used
// values; dl_dsigma may be the same array as dl_dweights.
template <typename S>
void weights_backward_to_sigma(int n_used, const S* sigma, const S* t_start, const S* t_end,
                               const S* weights, const S* dl_dweights,
                               std::type_identity_t<S> dl_dtransmittance,
                               S* dl_dsigma);

// exp(-sum_i sigma_i dt_i) over n samples (e.g. to stop a renderer's march).
template <typename S>
S ray_transmittance(int n, const S* sigma, const S* t_start, const S* t_end);

}  // namespace adf::field
