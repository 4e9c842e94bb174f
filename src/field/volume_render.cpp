#include "adf/field/volume_render.h"

#include <cmath>

namespace adf::field {

template <typename S>
RayComposite<S> composite_ray(int n, const S* sigma, const S* rgb, const S* t_start,
                              const S* t_end,
                              const std::type_identity_t<Eigen::Matrix<S, 3, 1>>& background,
                              std::type_identity_t<S> transmittance_min, S* weights_out) {
  RayComposite<S> out;
  S optical_depth = 0;  // sum_{j<i} a_j
  S transmittance = 1;
  int i = 0;
  for (; i < n && transmittance >= transmittance_min; ++i) {
    const S a = sigma[i] * (t_end[i] - t_start[i]);
    optical_depth += a;
    const S t_after = std::exp(-optical_depth);
    const S w = transmittance * -std::expm1(-a);  // (1 - exp(-a_i)) T_i without cancellation
    weights_out[i] = w;
    out.rgb += w * Eigen::Matrix<S, 3, 1>(rgb + 3 * i);
    out.depth_expected += w * S(0.5) * (t_start[i] + t_end[i]);
    transmittance = t_after;
  }
  out.n_used = i;
  for (; i < n; ++i) weights_out[i] = 0;
  out.transmittance = transmittance;
  out.opacity = S(1) - transmittance;
  out.rgb += transmittance * background;
  return out;
}

template <typename S>
void weights_backward_to_sigma(int n_used, const S* sigma, const S* t_start, const S* t_end,
                               const S* weights, const S* dl_dweights,
                               std::type_identity_t<S> dl_dtransmittance,
                               S* dl_dsigma) {
  S optical_depth = 0;
  for (int i = 0; i < n_used; ++i) optical_depth += sigma[i] * (t_end[i] - t_start[i]);
  const S t_final = std::exp(-optical_depth);
  // Backwards: optical_depth = sum_{j<=i} a_j, suffix = sum_{k>i} w_k g_k.
  S suffix = 0;
  for (int i = n_used - 1; i >= 0; --i) {
    const S dt = t_end[i] - t_start[i];
    const S t_after = std::exp(-optical_depth);  // T_{i+1}
    const S g = dl_dweights[i];  // read before dl_dsigma[i] is written (they may alias)
    dl_dsigma[i] = dt * (t_after * g - suffix - t_final * dl_dtransmittance);
    suffix += weights[i] * g;
    optical_depth -= sigma[i] * dt;
  }
}

template <typename S>
void composite_ray_backward(int n, const S* sigma, const S* rgb, const S* t_start,
                            const S* t_end,
                            const std::type_identity_t<Eigen::Matrix<S, 3, 1>>& background,
                            const S* weights, const RayComposite<S>& forward,
                            const RayCompositeGrad<S>& grad,
                            const std::type_identity_t<S>* dl_dweights_extra,
                            S* dl_dsigma, S* dl_drgb) {
  const int n_used = forward.n_used;
  // dL/dw_i = g_rgb . c_i + g_depth t_mid_i (+ extra); dL/dT_N = g_rgb . background - g_opacity.
  // dl_dsigma doubles as the dL/dw scratch: weights_backward_to_sigma reads g_i before it
  // overwrites entry i, walking backwards.
  for (int i = 0; i < n_used; ++i) {
    const Eigen::Matrix<S, 3, 1> c(rgb + 3 * i);
    S g = grad.rgb.dot(c) + grad.depth_expected * S(0.5) * (t_start[i] + t_end[i]);
    if (dl_dweights_extra != nullptr) g += dl_dweights_extra[i];
    dl_dsigma[i] = g;
    for (int k = 0; k < 3; ++k) dl_drgb[3 * i + k] = weights[i] * grad.rgb[k];
  }
  const S dl_dtransmittance = grad.rgb.dot(background) - grad.opacity;
  weights_backward_to_sigma(n_used, sigma, t_start, t_end, weights, dl_dsigma, dl_dtransmittance,
                            dl_dsigma);
  for (int i = n_used; i < n; ++i) {
    dl_dsigma[i] = 0;
    for (int k = 0; k < 3; ++k) dl_drgb[3 * i + k] = 0;
  }
}

template <typename S>
S ray_transmittance(int n, const S* sigma, const S* t_start, const S* t_end) {
  S optical_depth = 0;
  for (int i = 0; i < n; ++i) optical_depth += sigma[i] * (t_end[i] - t_start[i]);
  return std::exp(-optical_depth);
}

#define ADF_INSTANTIATE(S)                                                                     \
  template RayComposite<S> composite_ray<S>(int, const S*, const S*, const S*, const S*,       \
                                            const Eigen::Matrix<S, 3, 1>&, S, S*);             \
  template void composite_ray_backward<S>(int, const S*, const S*, const S*, const S*,         \
                                          const Eigen::Matrix<S, 3, 1>&, const S*,             \
                                          const RayComposite<S>&, const RayCompositeGrad<S>&,  \
                                          const S*, S*, S*);                                   \
  template void weights_backward_to_sigma<S>(int, const S*, const S*, const S*, const S*,      \
                                             const S*, S, S*);                                 \
  template S ray_transmittance<S>(int, const S*, const S*, const S*);
ADF_INSTANTIATE(float)
ADF_INSTANTIATE(double)
#undef ADF_INSTANTIATE

}  // namespace adf::field
