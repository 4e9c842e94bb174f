#pragma once
// Plain scalar reference of the whole field, one sample at a time, in Real = float or double.
// Written for obviousness, not speed; the tests compare the fast block kernels against it and
// check its gradients by finite differences. It shares only FieldConfig / ParamLayout and the
// SH constants with the fast path; the grid lookup is re-derived here.
//
// The grid coordinate x * N is formed in float, as the fast kernel does, so both pick the same
// cell for the same float position; everything after that runs in Real.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "adf/field/field_config.h"

namespace adf::field {

template <typename Real>
class ReferenceField {
 public:
  // Copies params (laid out as ParamLayout::build(config)) into Real.
  ReferenceField(const FieldConfig& config, std::span<const float> params);

  const ParamLayout& layout() const { return layout_; }
  std::vector<Real>& params() { return params_; }
  const std::vector<Real>& params() const { return params_; }

  struct Output {
    Real sigma;
    Real rgb[3];
  };
  Output forward(const Eigen::Vector3f& position, const Eigen::Vector3f& dir) const;

  // grad (n_params entries) += dL/dparams where dL/dsigma and dL/drgb are given.
  void backward(const Eigen::Vector3f& position, const Eigen::Vector3f& dir, Real dL_dsigma,
                const Real (&dL_drgb)[3], std::vector<Real>& grad) const;

 private:
  struct Trace;  // every intermediate of one forward
  void run(const Eigen::Vector3f& position, const Eigen::Vector3f& dir, Trace& t) const;

  FieldConfig config_;
  ParamLayout layout_;
  std::vector<Real> params_;
};

extern template class ReferenceField<float>;
extern template class ReferenceField<double>;

}  // namespace adf::field
