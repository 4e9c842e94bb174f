#include "adf/field/contraction.h"

namespace adf::field {

Eigen::Vector3f uncontract(const Eigen::Vector3f& u_contracted) {
  const float mu = inf_norm(u_contracted);
  if (mu <= 1.0f) return u_contracted;
  // |contract(x)|_inf = 2 - 1/m  =>  m = 1 / (2 - mu), x = u * m / mu.
  const float mu_clamped = std::min(mu, kContractedHalfExtent - 1e-6f);
  const float m = 1.0f / (kContractedHalfExtent - mu_clamped);
  return (m / mu) * u_contracted;
}

Eigen::Matrix3f contract_jacobian(const Eigen::Vector3f& x_work) {
  const float m = inf_norm(x_work);
  if (m <= 1.0f) return Eigen::Matrix3f::Identity();
  // u = g(m) x with g(m) = 2/m - 1/m^2, m = |x_k| for the dominant axis k.
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(x_work[i]) > std::abs(x_work[k])) k = i;
  const float g = 2.0f / m - 1.0f / (m * m);
  const float dg_dm = -2.0f / (m * m) + 2.0f / (m * m * m);
  const float dm_dxk = x_work[k] >= 0.0f ? 1.0f : -1.0f;
  Eigen::Matrix3f jac = g * Eigen::Matrix3f::Identity();
  jac.col(k) += (dg_dm * dm_dxk) * x_work;
  return jac;
}

}  // namespace adf::field
