#include "adf/field/ray_quantiles.h"

#include <algorithm>
#include <cmath>

namespace adf::field {
namespace {

// Fraction of interval i's length after which its cumulative weight is rho * w_i.
double length_fraction(double alpha, double rho) {
  if (alpha <= 1e-12) return rho;   // transparent limit: linear
  if (alpha >= 1.0) return 0.0;     // opaque: all the weight at the start
  return std::log1p(-rho * alpha) / std::log1p(-alpha);
}

// Fraction of w_i accumulated after a fraction f of the interval's length.
double weight_fraction(double alpha, double f) {
  if (alpha <= 1e-12) return f;
  if (alpha >= 1.0) return f > 0.0 ? 1.0 : 0.0;
  return -std::expm1(std::log1p(-alpha) * f) / alpha;
}

}  // namespace

template <typename S>
S weight_quantile(int n, const S* weights, const S* t_start, const S* t_end,
                  std::type_identity_t<S> q) {
  double cumulative = 0.0;
  const double target = static_cast<double>(q);
  for (int i = 0; i < n; ++i) {
    const double w = static_cast<double>(weights[i]);
    if (w > 0.0 && cumulative + w >= target) {
      const double transmittance = std::max(1.0 - cumulative, w);
      const double rho = std::clamp((target - cumulative) / w, 0.0, 1.0);
      const double dt = static_cast<double>(t_end[i]) - static_cast<double>(t_start[i]);
      return static_cast<S>(static_cast<double>(t_start[i]) +
                            dt * length_fraction(w / transmittance, rho));
    }
    cumulative += w;
  }
  return kNoSurface<S>;
}

template <typename S>
S weight_before(int n, const S* weights, const S* t_start, const S* t_end,
                std::type_identity_t<S> t_ray) {
  double cumulative = 0.0;
  const double t = static_cast<double>(t_ray);
  for (int i = 0; i < n; ++i) {
    const double w = static_cast<double>(weights[i]);
    const double t0 = static_cast<double>(t_start[i]);
    const double t1 = static_cast<double>(t_end[i]);
    if (t <= t0) break;
    if (t >= t1) {
      cumulative += w;
      continue;
    }
    if (w > 0.0) {
      const double transmittance = std::max(1.0 - cumulative, w);
      cumulative += w * weight_fraction(w / transmittance, (t - t0) / (t1 - t0));
    }
    break;
  }
  return static_cast<S>(cumulative);
}

template <typename S>
S field_confidence(int n, const S* weights, const S* t_start, const S* t_end,
                   std::type_identity_t<S> q_low, std::type_identity_t<S> q_high) {
  const S t_low = weight_quantile(n, weights, t_start, t_end, q_low);
  const S t_high = weight_quantile(n, weights, t_start, t_end, q_high);
  if (!std::isfinite(t_low) || !std::isfinite(t_high)) return kNoSurface<S>;
  const S sum = t_high + t_low;
  return sum > S(0) ? (t_high - t_low) / sum : S(0);
}

#define ADF_INSTANTIATE(S)                                                            \
  template S weight_quantile<S>(int, const S*, const S*, const S*, S);                \
  template S weight_before<S>(int, const S*, const S*, const S*, S);                  \
  template S field_confidence<S>(int, const S*, const S*, const S*, S, S);
ADF_INSTANTIATE(float)
ADF_INSTANTIATE(double)
#undef ADF_INSTANTIATE

}  // namespace adf::field
