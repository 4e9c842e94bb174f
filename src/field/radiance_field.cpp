#include "adf/field/radiance_field.h"

#include <algorithm>
#include <cmath>

#include "adf/core/error.h"
#include "adf/field/fast_exp.h"
#include "adf/field/gradient_buffer.h"
#include "adf/field/hash_grid.h"
#include "adf/field/mlp.h"
#include "adf/field/sh_encoding.h"
#include "adf/field/simd.h"
#include "adf/field/workspace.h"

namespace adf::field {
namespace {

constexpr int kMaxLayers = 8;  // FieldConfig::check bounds the hidden layer counts

inline std::size_t rows_floats(int rows) { return static_cast<std::size_t>(rows) * kBlockSize; }

std::int64_t rows_per_block(const FieldConfig& c) {
  return 3 + c.encoding_dims() + std::int64_t{c.density_hidden_layers} * c.density_hidden_width +
         c.color_input_dims() + std::int64_t{c.color_hidden_layers} * c.color_hidden_width + 3;
}

// splitmix64: a tiny portable generator, so parameters depend only on the seed.
struct SplitMix {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [-a, a].
  float symmetric(float a) {
    const float u = static_cast<float>(next() >> 40) * (1.0f / 16777216.0f);  // [0, 1)
    return (2.0f * u - 1.0f) * a;
  }
};

void fill_inputs(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> dirs,
                 std::int64_t first, int n_valid, float* pos, float* sh, bool with_dirs) {
  for (int s = 0; s < kBlockSize; ++s) {
    const bool valid = s < n_valid;
    const Eigen::Vector3f p = valid ? positions[static_cast<std::size_t>(first + s)] : Eigen::Vector3f(0.5f, 0.5f, 0.5f);
    pos[s] = p.x();
    pos[kBlockSize + s] = p.y();
    pos[2 * kBlockSize + s] = p.z();
    if (with_dirs) {
      const Eigen::Vector3f d = valid ? dirs[static_cast<std::size_t>(first + s)] : Eigen::Vector3f(0.0f, 0.0f, 1.0f);
      sh_encode_deg4(d.x(), d.y(), d.z(), sh + s, kBlockSize);
    }
  }
}

// sigma = exp(log-density), the density MLP's output 0, for a block's first n samples (one
// vectorised loop).
inline void density_from_log(const float* log_density, int n, float* sigma) {
  for (int s = 0; s < n; ++s) sigma[s] = exp_clamped(log_density[s]);
}

}  // namespace

struct RadianceField::BlockRows {
  float* pos = nullptr;
  float* enc = nullptr;
  float* density_hidden[kMaxLayers] = {};
  float* color_in = nullptr;  // density outputs (geo_feature_dims rows) then SH (16 rows)
  float* color_hidden[kMaxLayers] = {};
  float* rgb = nullptr;

  BlockRows(const FieldConfig& c, float* base) {
    float* p = base;
    auto take = [&p](int rows) {
      float* r = p;
      p += rows_floats(rows);
      return r;
    };
    pos = take(3);
    enc = take(c.encoding_dims());
    for (int k = 0; k < c.density_hidden_layers; ++k) density_hidden[k] = take(c.density_hidden_width);
    color_in = take(c.color_input_dims());
    for (int k = 0; k < c.color_hidden_layers; ++k) color_hidden[k] = take(c.color_hidden_width);
    rgb = take(3);
  }
  float* sh(const FieldConfig& c) const { return color_in + rows_floats(c.geo_feature_dims); }
};

void Workspace::reserve(const FieldConfig& config, const ParamLayout& layout, std::int64_t n) {
  block_floats_ = rows_per_block(config) * kBlockSize;
  const std::int64_t blocks = (n + kBlockSize - 1) / kBlockSize;
  if (blocks > capacity_blocks_ || static_cast<std::int64_t>(acts_.size()) < blocks * block_floats_) {
    acts_.resize(static_cast<std::size_t>(blocks * block_floats_));
    capacity_blocks_ = blocks;
  }
  const std::size_t scratch = 2 * rows_floats(layout.max_width);
  if (scratch_.size() < scratch) scratch_.resize(scratch);
}

RadianceField::RadianceField(const FieldConfig& config)
    : config_(config), layout_(ParamLayout::build(config)) {
  params_.resize(static_cast<std::size_t>(layout_.n_params()));
  initialize(config.seed);
}

void RadianceField::initialize(std::uint64_t seed) {
  drop_inference_snapshots();
  SplitMix rng{seed};
  for (std::int64_t i = 0; i < layout_.n_grid_params; ++i) params_[static_cast<std::size_t>(i)] = rng.symmetric(1e-4f);
  auto init = [&](const std::vector<MatrixLayout>& layers) {
    for (const MatrixLayout& m : layers) {
      const float a = std::sqrt(6.0f / static_cast<float>(m.rows + m.cols));
      for (float& w : weights(m)) w = rng.symmetric(a);
    }
  };
  init(layout_.density_layers);
  init(layout_.color_layers);
}

void RadianceField::freeze_inference_grid() {
  if (config_.n_features_per_level != kHalfGridFeatures) return;  // fp32 path only (header)
  inference_grid_.assign(
      static_cast<std::size_t>(layout_.n_grid_params / kHalfGridFeatures + kHalfTablePadding), 0u);
  hash_grid_pack_half(layout_, params_.data(), inference_grid_.data());
}

namespace {

// Each layer's weights in `params` packed by `pack` (pack_bf16_matrix or pack_bf16_transposed).
std::vector<Bf16Matrix> pack_layers(const float* params, const std::vector<MatrixLayout>& layers,
                                    Bf16Matrix (*pack)(const float*, int, int)) {
  std::vector<Bf16Matrix> out;
  for (const MatrixLayout& m : layers) out.push_back(pack(params + m.offset, m.rows, m.cols));
  return out;
}

}  // namespace

void RadianceField::freeze_inference_network() {
  if (!bf16_layers_supported()) return;
  inference_density_ = pack_layers(params_.data(), layout_.density_layers, pack_bf16_matrix);
  inference_color_ = pack_layers(params_.data(), layout_.color_layers, pack_bf16_matrix);
}

// The bf16 weight gradient writes 16 lanes a weight: the gradient buffer's kLanes.
bool RadianceField::training_network_supported() { return bf16_layers_supported() && kLanes == 16; }

void RadianceField::freeze_training_network() {
  if (!training_network_supported()) return;
  training_density_ = pack_layers(params_.data(), layout_.density_layers, pack_bf16_matrix);
  training_color_ = pack_layers(params_.data(), layout_.color_layers, pack_bf16_matrix);
  training_density_t_ = pack_layers(params_.data(), layout_.density_layers, pack_bf16_transposed);
  training_color_t_ = pack_layers(params_.data(), layout_.color_layers, pack_bf16_transposed);
}

const std::vector<Bf16Matrix>& RadianceField::bf16_layers(bool use_inference, bool density) const {
  if (use_inference) return density ? inference_density_ : inference_color_;
  return density ? training_density_ : training_color_;
}

void RadianceField::encode_and_density(const BlockRows& r, bool use_inference) const {
  const float* p = params_.data();
  if (use_inference && has_inference_grid())
    hash_grid_encode_block_half(config_, layout_, inference_grid_.data(), r.pos, r.enc);
  else
    hash_grid_encode_block(config_, layout_, p, r.pos, r.enc);
  const float* in = r.enc;
  const int n = static_cast<int>(layout_.density_layers.size());
  for (int k = 0; k < n; ++k) {
    const MatrixLayout& m = layout_.density_layers[static_cast<std::size_t>(k)];
    const bool last = k == n - 1;
    float* out = last ? r.color_in : r.density_hidden[k];
    const Activation act = last ? Activation::none : Activation::relu;
    const std::vector<Bf16Matrix>& bf16 = bf16_layers(use_inference, true);
    if (!bf16.empty())
      mlp_layer_forward_bf16(bf16[static_cast<std::size_t>(k)], in, out, act);
    else
      mlp_layer_forward(p + m.offset, m.rows, m.cols, in, out, act);
    in = out;
  }
}

void RadianceField::color(const BlockRows& r, bool use_inference) const {
  const float* p = params_.data();
  const float* in = r.color_in;
  const int n = static_cast<int>(layout_.color_layers.size());
  for (int k = 0; k < n; ++k) {
    const MatrixLayout& m = layout_.color_layers[static_cast<std::size_t>(k)];
    const bool last = k == n - 1;
    float* out = last ? r.rgb : r.color_hidden[k];
    const Activation act = last ? Activation::none : Activation::relu;
    const std::vector<Bf16Matrix>& bf16 = bf16_layers(use_inference, false);
    if (!bf16.empty())
      mlp_layer_forward_bf16(bf16[static_cast<std::size_t>(k)], in, out, act);
    else
      mlp_layer_forward(p + m.offset, m.rows, m.cols, in, out, act);
    in = out;
  }
  for (std::size_t i = 0; i < rows_floats(3); ++i) r.rgb[i] = sigmoid_fast(r.rgb[i]);
}

namespace {

// One block of activations for the inference paths, per thread, allocated on first use.
float* inference_block(std::size_t floats) {
  thread_local std::vector<float, AlignedAllocator<float>> block;
  if (block.size() < floats) block.resize(floats);
  return block.data();
}

}  // namespace

void RadianceField::forward_density(std::span<const Eigen::Vector3f> positions, std::span<float> sigma_out) const {
  forward_density_features(positions, sigma_out, {});
}

void RadianceField::forward_inference(std::span<const Eigen::Vector3f> positions,
                                      std::span<const Eigen::Vector3f> dirs, std::span<float> sigma_out,
                                      std::span<Eigen::Vector3f> rgb_out) const {
  ADF_CHECK(dirs.size() == positions.size() && sigma_out.size() == positions.size() &&
                rgb_out.size() == positions.size(),
            "forward_inference: size mismatch");
  const auto n = static_cast<std::int64_t>(positions.size());
  const BlockRows r(config_, inference_block(static_cast<std::size_t>(rows_per_block(config_) * kBlockSize)));
  for (std::int64_t first = 0; first < n; first += kBlockSize) {
    const int valid = static_cast<int>(std::min<std::int64_t>(kBlockSize, n - first));
    fill_inputs(positions, dirs, first, valid, r.pos, r.sh(config_), true);
    encode_and_density(r, true);
    color(r, true);
    density_from_log(r.color_in, valid, sigma_out.data() + first);
    for (int s = 0; s < valid; ++s)
      rgb_out[static_cast<std::size_t>(first + s)] =
          Eigen::Vector3f(r.rgb[s], r.rgb[kBlockSize + s], r.rgb[2 * kBlockSize + s]);
  }
}

void RadianceField::forward_density_features(std::span<const Eigen::Vector3f> positions, std::span<float> sigma_out,
                                             std::span<float> features_out) const {
  const auto geo = static_cast<std::size_t>(config_.geo_feature_dims);
  const bool with_features = !features_out.empty();
  ADF_CHECK(sigma_out.size() == positions.size() && (!with_features || features_out.size() == positions.size() * geo),
            "forward_density_features: size mismatch");
  const auto n = static_cast<std::int64_t>(positions.size());
  const BlockRows r(config_, inference_block(static_cast<std::size_t>(rows_per_block(config_) * kBlockSize)));
  for (std::int64_t first = 0; first < n; first += kBlockSize) {
    const int valid = static_cast<int>(std::min<std::int64_t>(kBlockSize, n - first));
    fill_inputs(positions, {}, first, valid, r.pos, nullptr, false);
    encode_and_density(r, true);
    density_from_log(r.color_in, valid, sigma_out.data() + first);
    if (!with_features) continue;
    for (int s = 0; s < valid; ++s) {
      float* f = features_out.data() + static_cast<std::size_t>(first + s) * geo;
      for (std::size_t d = 0; d < geo; ++d) f[d] = r.color_in[d * kBlockSize + static_cast<std::size_t>(s)];
    }
  }
}

void RadianceField::forward_color(std::span<const float> features, std::span<const Eigen::Vector3f> dirs,
                                  std::span<Eigen::Vector3f> rgb_out) const {
  const auto geo = static_cast<std::size_t>(config_.geo_feature_dims);
  ADF_CHECK(features.size() == dirs.size() * geo && rgb_out.size() == dirs.size(), "forward_color: size mismatch");
  color_rows(features, dirs, rgb_out, [](std::size_t j) { return j; });
}

void RadianceField::forward_color(std::span<const float> features, std::span<const Eigen::Vector3f> dirs,
                                  std::span<const int> rows, std::span<Eigen::Vector3f> rgb_out) const {
  const auto geo = static_cast<std::size_t>(config_.geo_feature_dims);
  ADF_CHECK(features.size() == dirs.size() * geo && rgb_out.size() == rows.size(), "forward_color: size mismatch");
  for (const int row : rows)
    ADF_CHECK(row >= 0 && static_cast<std::size_t>(row) < dirs.size(), "forward_color: row out of range");
  color_rows(features, dirs, rgb_out, [&](std::size_t j) { return static_cast<std::size_t>(rows[j]); });
}

template <typename Source>
void RadianceField::color_rows(std::span<const float> features, std::span<const Eigen::Vector3f> dirs,
                               std::span<Eigen::Vector3f> rgb_out, const Source& source) const {
  const auto geo = static_cast<std::size_t>(config_.geo_feature_dims);
  const auto n = static_cast<std::int64_t>(rgb_out.size());
  const BlockRows r(config_, inference_block(static_cast<std::size_t>(rows_per_block(config_) * kBlockSize)));
  float* sh = r.sh(config_);
  for (std::int64_t first = 0; first < n; first += kBlockSize) {
    const int valid = static_cast<int>(std::min<std::int64_t>(kBlockSize, n - first));
    for (int s = 0; s < kBlockSize; ++s) {
      const bool ok = s < valid;
      const std::size_t i = ok ? source(static_cast<std::size_t>(first + s)) : 0;
      for (std::size_t d = 0; d < geo; ++d)
        r.color_in[d * kBlockSize + static_cast<std::size_t>(s)] = ok ? features[i * geo + d] : 0.0f;
      const Eigen::Vector3f dir = ok ? dirs[i] : Eigen::Vector3f(0.0f, 0.0f, 1.0f);
      sh_encode_deg4(dir.x(), dir.y(), dir.z(), sh + s, kBlockSize);
    }
    color(r, true);
    for (int s = 0; s < valid; ++s)
      rgb_out[static_cast<std::size_t>(first + s)] =
          Eigen::Vector3f(r.rgb[s], r.rgb[kBlockSize + s], r.rgb[2 * kBlockSize + s]);
  }
}

void RadianceField::forward(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> dirs,
                            std::span<float> sigma_out, std::span<Eigen::Vector3f> rgb_out, Workspace& ws) const {
  ADF_CHECK(dirs.size() == positions.size() && sigma_out.size() == positions.size() &&
                rgb_out.size() == positions.size(),
            "forward: size mismatch");
  const auto n = static_cast<std::int64_t>(positions.size());
  ws.reserve(config_, layout_, n);
  ws.n_samples_ = n;
  for (std::int64_t b = 0, first = 0; first < n; ++b, first += kBlockSize) {
    const int valid = static_cast<int>(std::min<std::int64_t>(kBlockSize, n - first));
    const BlockRows r(config_, ws.acts_.data() + b * ws.block_floats_);
    fill_inputs(positions, dirs, first, valid, r.pos, r.sh(config_), true);
    encode_and_density(r, false);  // training: the fp32 grid; the training snapshot's layers if frozen
    color(r, false);
    density_from_log(r.color_in, valid, sigma_out.data() + first);
    for (int s = 0; s < valid; ++s)
      rgb_out[static_cast<std::size_t>(first + s)] =
          Eigen::Vector3f(r.rgb[s], r.rgb[kBlockSize + s], r.rgb[2 * kBlockSize + s]);
  }
}

void RadianceField::backward(Workspace& ws, std::span<const float> dL_dsigma,
                             std::span<const Eigen::Vector3f> dL_drgb, GradientBuffer& grads) const {
  const std::int64_t n = ws.n_samples_;
  ADF_CHECK(static_cast<std::int64_t>(dL_dsigma.size()) == n && static_cast<std::int64_t>(dL_drgb.size()) == n,
            "backward: gradient count differs from the forward sample count");
  ADF_CHECK(grads.n_grid() == layout_.n_grid_params && grads.n_mlp() == layout_.n_mlp_params,
            "backward: gradient buffer not allocated for this layout");
  const float* p = params_.data();
  float* mlp_lanes = grads.mlp_lanes();
  auto lanes_of = [&](const MatrixLayout& m) { return mlp_lanes + (m.offset - layout_.n_grid_params) * kLanes; };
  float* cur = ws.scratch_.data();
  float* next = cur + rows_floats(layout_.max_width);
  const bool bf16 = has_training_network();
  // One layer's weight gradient and input gradient, in bf16 with a training snapshot.
  const auto layer_backward = [&](const MatrixLayout& m, const Bf16Matrix* wt, const float* dout, const float* in,
                                  int din_rows, const float* relu_out, float* din) {
    if (bf16) {
      mlp_layer_accumulate_weight_gradient_bf16(dout, m.rows, in, m.cols, lanes_of(m));
      mlp_layer_backward_input_bf16(*wt, din_rows, dout, relu_out, din);
    } else {
      mlp_layer_accumulate_weight_gradient(dout, m.rows, in, m.cols, lanes_of(m));
      mlp_layer_backward_input(p + m.offset, m.rows, m.cols, din_rows, dout, relu_out, din);
    }
  };

  for (std::int64_t b = 0, first = 0; first < n; ++b, first += kBlockSize) {
    const int valid = static_cast<int>(std::min<std::int64_t>(kBlockSize, n - first));
    const BlockRows r(config_, ws.acts_.data() + b * ws.block_floats_);

    // Sigmoid backward into cur (3 rows); padded samples get zero gradient.
    for (int c = 0; c < 3; ++c) {
      float* d = cur + rows_floats(c);
      const float* y = r.rgb + rows_floats(c);
      for (int s = 0; s < kBlockSize; ++s) {
        const float g = s < valid ? dL_drgb[static_cast<std::size_t>(first + s)][c] : 0.0f;
        d[s] = g * y[s] * (1.0f - y[s]);
      }
    }
    // Colour MLP, last layer first. Layer 0's input gradient is needed only for the density
    // features (the first geo_feature_dims rows of its input), which have no activation.
    for (int k = static_cast<int>(layout_.color_layers.size()) - 1; k >= 0; --k) {
      const MatrixLayout& m = layout_.color_layers[static_cast<std::size_t>(k)];
      const float* in = k == 0 ? r.color_in : r.color_hidden[k - 1];
      const Bf16Matrix* wt = bf16 ? &training_color_t_[static_cast<std::size_t>(k)] : nullptr;
      layer_backward(m, wt, cur, in, k > 0 ? m.cols : config_.geo_feature_dims, k > 0 ? in : nullptr, next);
      std::swap(cur, next);
    }
    // trunc_exp backward on density output 0.
    for (int s = 0; s < valid; ++s) {
      const float x = std::clamp(r.color_in[s], -15.0f, 15.0f);
      cur[s] += dL_dsigma[static_cast<std::size_t>(first + s)] * exp_clamped(x);
    }
    // Density MLP, last layer first; layer 0's input gradient is dL/d encoding.
    for (int k = static_cast<int>(layout_.density_layers.size()) - 1; k >= 0; --k) {
      const MatrixLayout& m = layout_.density_layers[static_cast<std::size_t>(k)];
      const float* in = k == 0 ? r.enc : r.density_hidden[k - 1];
      const Bf16Matrix* wt = bf16 ? &training_density_t_[static_cast<std::size_t>(k)] : nullptr;
      layer_backward(m, wt, cur, in, m.cols, k > 0 ? in : nullptr, next);
      std::swap(cur, next);
    }
    hash_grid_backward_block(config_, layout_, r.pos, valid, cur, grads.grid(), grads.chunk_touched());
  }
}

}  // namespace adf::field
