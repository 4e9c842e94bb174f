#include "adf/field/distortion_loss.h"

#include <cmath>

namespace adf::field {

template <typename S>
S distortion_loss(int n, const S* weights, const S* s_start, const S* s_end) {
  S w_prefix = 0, wm_prefix = 0;  // sums over j < i of w_j and w_j sm_j
  S cross = 0, self = 0;
  for (int i = 0; i < n; ++i) {
    const S w = weights[i];
    const S mid = S(0.5) * (s_start[i] + s_end[i]);
    cross += w * (mid * w_prefix - wm_prefix);  // pairs j < i: sm_i >= sm_j
    self += w * w * (s_end[i] - s_start[i]);
    w_prefix += w;
    wm_prefix += w * mid;
  }
  return S(2) * cross + self / S(3);
}

template <typename S>
void distortion_loss_backward(int n, const S* weights, const S* s_start, const S* s_end,
                              std::type_identity_t<S> scale, S* dl_dweights) {
  S w_total = 0, wm_total = 0;
  for (int i = 0; i < n; ++i) {
    w_total += weights[i];
    wm_total += weights[i] * S(0.5) * (s_start[i] + s_end[i]);
  }
  S w_prefix = 0, wm_prefix = 0;
  for (int k = 0; k < n; ++k) {
    const S w = weights[k];
    const S mid = S(0.5) * (s_start[k] + s_end[k]);
    const S w_suffix = w_total - w_prefix - w;
    const S wm_suffix = wm_total - wm_prefix - w * mid;
    // sum_j w_j |sm_k - sm_j| split into j < k and j > k.
    const S spread = (mid * w_prefix - wm_prefix) + (wm_suffix - mid * w_suffix);
    dl_dweights[k] += scale * (S(2) * spread + S(2) / S(3) * w * (s_end[k] - s_start[k]));
    w_prefix += w;
    wm_prefix += w * mid;
  }
}

template <typename S>
S distortion_loss_reference(int n, const S* weights, const S* s_start, const S* s_end) {
  S loss = 0;
  for (int i = 0; i < n; ++i) {
    const S mid_i = S(0.5) * (s_start[i] + s_end[i]);
    for (int j = 0; j < n; ++j) {
      const S mid_j = S(0.5) * (s_start[j] + s_end[j]);
      loss += weights[i] * weights[j] * std::abs(mid_i - mid_j);
    }
    loss += weights[i] * weights[i] * (s_end[i] - s_start[i]) / S(3);
  }
  return loss;
}

#define ADF_INSTANTIATE(S)                                                                  \
  template S distortion_loss<S>(int, const S*, const S*, const S*);                         \
  template void distortion_loss_backward<S>(int, const S*, const S*, const S*, S, S*);      \
  template S distortion_loss_reference<S>(int, const S*, const S*, const S*);
ADF_INSTANTIATE(float)
ADF_INSTANTIATE(double)
#undef ADF_INSTANTIATE

}  // namespace adf::field
