#include "adf/field/reference_field.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "adf/core/error.h"
#include "adf/field/sh_encoding.h"

namespace adf::field {
namespace {

struct Corner {
  std::uint64_t index;  // entry within the level
  double frac[3];       // fractional position in the cell, per axis
  std::uint32_t bits;   // corner offset bits (x: 1, y: 2, z: 4)
};

// The 8 corners of the cell containing `position` at `level`, re-derived independently of
// hash_grid.h.
void corners(const GridLevel& level, std::uint32_t table_size, const Eigen::Vector3f& position, Corner out[8]) {
  std::int64_t cell[3];
  double frac[3];
  for (int a = 0; a < 3; ++a) {
    const float p = position[a] * static_cast<float>(level.resolution);  // float, as the fast path
    std::int64_t c = static_cast<std::int64_t>(std::floor(p));
    c = std::clamp<std::int64_t>(c, 0, std::int64_t{level.resolution} - 1);
    cell[a] = c;
    frac[a] = std::clamp(static_cast<double>(p) - static_cast<double>(c), 0.0, 1.0);
  }
  for (std::uint32_t k = 0; k < 8; ++k) {
    const std::uint64_t x = static_cast<std::uint64_t>(cell[0]) + (k & 1);
    const std::uint64_t y = static_cast<std::uint64_t>(cell[1]) + ((k >> 1) & 1);
    const std::uint64_t z = static_cast<std::uint64_t>(cell[2]) + ((k >> 2) & 1);
    std::uint64_t index;
    if (level.dense) {
      const std::uint64_t side = std::uint64_t{level.resolution} + 1;
      index = x + y * side + z * side * side;
    } else {
      const std::uint32_t yz =
          (static_cast<std::uint32_t>(y) * 2654435761u) ^ (static_cast<std::uint32_t>(z) * 805459861u);
      const std::uint32_t h =
          level.hash_add_x ? static_cast<std::uint32_t>(x) + yz : static_cast<std::uint32_t>(x) ^ yz;
      index = h % table_size;
    }
    out[k] = Corner{index, {frac[0], frac[1], frac[2]}, k};
  }
}

template <typename Real>
Real corner_weight(const Corner& c) {
  Real w = 1;
  for (int a = 0; a < 3; ++a) {
    const Real f = static_cast<Real>(c.frac[a]);
    w *= ((c.bits >> a) & 1) ? f : Real(1) - f;
  }
  return w;
}

// y = W x for a row-major rows x cols matrix.
template <typename Real>
void matvec(const Real* w, int rows, int cols, const std::vector<Real>& x, std::vector<Real>& y) {
  y.assign(static_cast<std::size_t>(rows), Real(0));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) y[static_cast<std::size_t>(r)] += w[r * cols + c] * x[static_cast<std::size_t>(c)];
}

}  // namespace

template <typename Real>
struct ReferenceField<Real>::Trace {
  std::vector<Real> enc;
  std::vector<std::vector<Real>> density;  // density[0] = enc, then each layer's output
  std::vector<std::vector<Real>> color;    // color[0] = density out ++ SH, then each layer's output
  Real sigma = 0;
  Real rgb[3] = {};
};

template <typename Real>
ReferenceField<Real>::ReferenceField(const FieldConfig& config, std::span<const float> params)
    : config_(config), layout_(ParamLayout::build(config)), params_(params.begin(), params.end()) {
  ADF_CHECK(static_cast<std::int64_t>(params.size()) == layout_.n_params(), "reference: parameter count");
}

template <typename Real>
void ReferenceField<Real>::run(const Eigen::Vector3f& position, const Eigen::Vector3f& dir, Trace& t) const {
  const int F = config_.n_features_per_level;
  t.enc.assign(static_cast<std::size_t>(config_.encoding_dims()), Real(0));
  for (int l = 0; l < config_.n_levels; ++l) {
    const GridLevel& level = layout_.levels[static_cast<std::size_t>(l)];
    Corner cs[8];
    corners(level, config_.hashmap_size(), position, cs);
    for (const Corner& c : cs) {
      const Real w = corner_weight<Real>(c);
      for (int f = 0; f < F; ++f)
        t.enc[static_cast<std::size_t>(l * F + f)] +=
            w * params_[static_cast<std::size_t>(level.offset + static_cast<std::int64_t>(c.index) * F + f)];
    }
  }
  t.density.assign(1, t.enc);
  for (std::size_t k = 0; k < layout_.density_layers.size(); ++k) {
    const MatrixLayout& m = layout_.density_layers[k];
    std::vector<Real> y;
    matvec(params_.data() + m.offset, m.rows, m.cols, t.density.back(), y);
    if (k + 1 < layout_.density_layers.size())
      for (Real& v : y) v = std::max(v, Real(0));
    t.density.push_back(y);
  }
  t.sigma = std::exp(t.density.back()[0]);

  std::vector<Real> color_in = t.density.back();
  Real sh[kShCoefficients];
  sh_encode_deg4<Real>(static_cast<Real>(dir.x()), static_cast<Real>(dir.y()), static_cast<Real>(dir.z()), sh, 1);
  color_in.insert(color_in.end(), sh, sh + kShCoefficients);
  t.color.assign(1, color_in);
  for (std::size_t k = 0; k < layout_.color_layers.size(); ++k) {
    const MatrixLayout& m = layout_.color_layers[k];
    std::vector<Real> y;
    matvec(params_.data() + m.offset, m.rows, m.cols, t.color.back(), y);
    if (k + 1 < layout_.color_layers.size())
      for (Real& v : y) v = std::max(v, Real(0));
    t.color.push_back(y);
  }
  for (int c = 0; c < 3; ++c) t.rgb[c] = Real(1) / (Real(1) + std::exp(-t.color.back()[static_cast<std::size_t>(c)]));
}

template <typename Real>
typename ReferenceField<Real>::Output ReferenceField<Real>::forward(const Eigen::Vector3f& position,
                                                                    const Eigen::Vector3f& dir) const {
  Trace t;
  run(position, dir, t);
  return Output{t.sigma, {t.rgb[0], t.rgb[1], t.rgb[2]}};
}

template <typename Real>
void ReferenceField<Real>::backward(const Eigen::Vector3f& position, const Eigen::Vector3f& dir, Real dL_dsigma,
                                    const Real (&dL_drgb)[3], std::vector<Real>& grad) const {
  ADF_CHECK(static_cast<std::int64_t>(grad.size()) == layout_.n_params(), "reference: gradient size");
  Trace t;
  run(position, dir, t);

  // Backprop one matrix: given dy (output gradient), add dW and return dx = W^T dy.
  auto back = [&](const MatrixLayout& m, const std::vector<Real>& x, const std::vector<Real>& dy) {
    std::vector<Real> dx(static_cast<std::size_t>(m.cols), Real(0));
    for (int r = 0; r < m.rows; ++r) {
      for (int c = 0; c < m.cols; ++c) {
        const std::size_t wi = static_cast<std::size_t>(m.offset + r * m.cols + c);
        grad[wi] += dy[static_cast<std::size_t>(r)] * x[static_cast<std::size_t>(c)];
        dx[static_cast<std::size_t>(c)] += params_[wi] * dy[static_cast<std::size_t>(r)];
      }
    }
    return dx;
  };

  std::vector<Real> d(3);
  for (int c = 0; c < 3; ++c) d[static_cast<std::size_t>(c)] = dL_drgb[c] * t.rgb[c] * (Real(1) - t.rgb[c]);
  for (std::size_t k = layout_.color_layers.size(); k-- > 0;) {
    std::vector<Real> dx = back(layout_.color_layers[k], t.color[k], d);
    if (k > 0)  // ReLU between colour layers
      for (std::size_t i = 0; i < dx.size(); ++i)
        if (!(t.color[k][i] > Real(0))) dx[i] = Real(0);
    d = dx;
  }
  d.resize(static_cast<std::size_t>(config_.geo_feature_dims));  // SH inputs have no parameters
  const Real out0 = t.density.back()[0];
  d[0] += dL_dsigma * std::exp(std::clamp(out0, Real(-15), Real(15)));  // trunc_exp backward
  for (std::size_t k = layout_.density_layers.size(); k-- > 0;) {
    std::vector<Real> dx = back(layout_.density_layers[k], t.density[k], d);
    if (k > 0)
      for (std::size_t i = 0; i < dx.size(); ++i)
        if (!(t.density[k][i] > Real(0))) dx[i] = Real(0);
    d = dx;
  }
  const int F = config_.n_features_per_level;
  for (int l = 0; l < config_.n_levels; ++l) {
    const GridLevel& level = layout_.levels[static_cast<std::size_t>(l)];
    Corner cs[8];
    corners(level, config_.hashmap_size(), position, cs);
    for (const Corner& c : cs) {
      const Real w = corner_weight<Real>(c);
      for (int f = 0; f < F; ++f)
        grad[static_cast<std::size_t>(level.offset + static_cast<std::int64_t>(c.index) * F + f)] +=
            w * d[static_cast<std::size_t>(l * F + f)];
    }
  }
}

template class ReferenceField<float>;
template class ReferenceField<double>;

}  // namespace adf::field
