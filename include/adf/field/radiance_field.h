#pragma once
// The Instant-NGP radiance field: hash encoding -> density MLP -> (density features ++ SH(dir))
// -> colour MLP. Batched CPU kernels over blocks of kBlockSize samples.
//
//   sigma = trunc_exp(density_out[0])   (forward exp(x); backward exp(clamp(x, -15, 15)))
//   rgb   = sigmoid(colour_out)
//
// Threading and determinism: every method is const on the field and may run concurrently
// from many threads, each with its own Workspace and GradientBuffer. For bit-identical
// gradients regardless of thread count, the trainer splits a batch into a fixed number K of
// contiguous chunks, chunk i always accumulating into GradientBuffer i (blocks in order, e.g.
// adf::parallel_for(0, K, 1, ...)), then calls reduce_gradients, which sums buffers 0..K-1 in
// order. Which OS thread runs a chunk then no longer matters.
//
// bf16 training snapshot: freeze_training_network() packs the MLP weights (and their
// transposes) to bf16, and from then on forward() and backward() run every MLP layer in bf16
// with fp32 sums (mlp_bf16.h: the forward, the input gradient and the weight gradient); the
// hash grid, the activations kept in the Workspace and the gradients stay fp32. The trainer
// re-freezes after every Adam step (the parameter accessors drop it, as below).
//
// fp16 inference snapshot: freeze_inference_grid() copies the hash grid, rounded to binary16
// (two features of an entry in one uint32, hash_grid.h), and from then on forward_density,
// forward_inference and forward_density_features encode from that copy (half the bytes per
// lookup, one AVX-512 gather per corner for both features). forward() and backward() use the
// fp32 grid (and the fp32 layers unless a training snapshot is frozen). The snapshots can never go stale: every non-const accessor that can change the
// parameters (params(), grid_params(), mlp_params(), weights()) and initialize() drop it;
// copies and moves carry it together with the parameters it was built from. So freeze after
// the last change (as RenderModel, render_model.h, does for renders and bakes), and do not
// write through a span obtained before a later freeze. Freezing is not thread-safe against
// concurrent inference. Only F = 2 features per level has a packing; for F = 1, 4, 8 freeze is
// a no-op and inference stays on the fp32 grid (has_inference_grid() says which).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "adf/field/aligned_allocator.h"
#include "adf/field/field_config.h"
#include "adf/field/mlp_bf16.h"

namespace adf::field {

class GradientBuffer;  // gradient_buffer.h
class Workspace;       // workspace.h

class RadianceField {
 public:
  // Checks the config (InputError on bad sizes), allocates and initialises from config.seed.
  explicit RadianceField(const FieldConfig& config);

  const FieldConfig& config() const { return config_; }
  const ParamLayout& layout() const { return layout_; }

  // All parameters, grid first then MLP matrices (see field_config.h for the layout). The
  // non-const accessors drop the fp16 inference snapshot (the caller may write through them).
  std::span<float> params() {
    drop_inference_snapshots();
    return params_;
  }
  std::span<const float> params() const { return params_; }
  std::span<float> grid_params() { return params().first(static_cast<std::size_t>(layout_.n_grid_params)); }
  std::span<float> mlp_params() { return params().subspan(static_cast<std::size_t>(layout_.n_grid_params)); }
  std::span<float> weights(const MatrixLayout& m) {
    return params().subspan(static_cast<std::size_t>(m.offset), static_cast<std::size_t>(m.size()));
  }

  // Grid uniform in [-1e-4, 1e-4]; each matrix uniform in +-sqrt(6 / (fan_in + fan_out)).
  // Drops the inference snapshot.
  void initialize(std::uint64_t seed);

  // Builds the fp16 snapshot of the grid from the current parameters (round to nearest even;
  // 4 bytes per entry, 24 MB for the default config). No-op unless n_features_per_level == 2.
  void freeze_inference_grid();
  bool has_inference_grid() const { return !inference_grid_.empty(); }
  // Builds the bf16 snapshot of the MLP weights (mlp_bf16.h) from the current parameters; from
  // then on the inference paths (forward_density, forward_inference, forward_density_features,
  // forward_color) run their layers in bf16. Same staleness rules as the grid snapshot (the
  // same accessors drop both). No-op without bf16_layers_supported().
  void freeze_inference_network();
  bool has_inference_network() const { return !inference_density_.empty(); }
  // Builds the bf16 training snapshot (above) from the current parameters: forward() and
  // backward() then run their MLP layers in bf16. Same staleness rules. No-op without
  // bf16_layers_supported() (training stays fp32).
  void freeze_training_network();
  bool has_training_network() const { return !training_density_.empty(); }
  // Whether freeze_training_network builds a snapshot in this build on this CPU.
  static bool training_network_supported();

  // Density only (occupancy-grid updates). positions in [0,1]^3.
  void forward_density(std::span<const Eigen::Vector3f> positions, std::span<float> sigma_out) const;
  // Density and colour without keeping activations (rendering). dirs are unit vectors.
  void forward_inference(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> dirs,
                         std::span<float> sigma_out, std::span<Eigen::Vector3f> rgb_out) const;
  // Deferred colour (rendering): forward_density_features returns what forward_inference
  // would for sigma plus the colour MLP's density inputs (geo_feature_dims floats per sample,
  // sample-major; features_out may be empty: density only); forward_color turns any subset of
  // them, with view directions, into the colours forward_inference gives for those samples
  // (bit-identical). A renderer thus pays the colour MLP only for samples whose weight matters.
  void forward_density_features(std::span<const Eigen::Vector3f> positions, std::span<float> sigma_out,
                                std::span<float> features_out) const;
  void forward_color(std::span<const float> features, std::span<const Eigen::Vector3f> dirs,
                     std::span<Eigen::Vector3f> rgb_out) const;
  // The same for the samples `rows` of features / dirs, read in place (rgb_out[j] is sample
  // rows[j]'s colour): a renderer colours its subset without copying it out first.
  void forward_color(std::span<const float> features, std::span<const Eigen::Vector3f> dirs,
                     std::span<const int> rows, std::span<Eigen::Vector3f> rgb_out) const;
  // Training forward: also keeps in `ws` what backward needs (ws grows if needed).
  void forward(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> dirs,
               std::span<float> sigma_out, std::span<Eigen::Vector3f> rgb_out, Workspace& ws) const;
  // Accumulates dL/dparams for the samples of the last forward(ws) into grads (must be
  // allocated for this layout). dL_dsigma and dL_drgb have ws.n_samples() entries.
  void backward(Workspace& ws, std::span<const float> dL_dsigma, std::span<const Eigen::Vector3f> dL_drgb,
                GradientBuffer& grads) const;

 private:
  struct BlockRows;  // row pointers of one block's activations
  // use_inference: encode from the fp16 grid snapshot and run the bf16 layers where there are
  // snapshots (inference only; training passes false).
  void encode_and_density(const BlockRows& rows, bool use_inference) const;
  void color(const BlockRows& rows, bool use_inference) const;
  // The bf16 layers the inference paths (use_inference) or training run; empty: fp32.
  const std::vector<Bf16Matrix>& bf16_layers(bool use_inference, bool density) const;
  // forward_color's loop: rgb_out[j] from features / dirs row source(j).
  template <typename Source>
  void color_rows(std::span<const float> features, std::span<const Eigen::Vector3f> dirs,
                  std::span<Eigen::Vector3f> rgb_out, const Source& source) const;
  void drop_inference_snapshots() {
    inference_grid_ = {}, inference_density_ = {}, inference_color_ = {};
    training_density_ = {}, training_color_ = {}, training_density_t_ = {}, training_color_t_ = {};
  }

  FieldConfig config_;
  ParamLayout layout_;
  std::vector<float, AlignedAllocator<float>> params_;
  // fp16 grid entries (hash_grid_pack_half), empty when not frozen.
  std::vector<std::uint32_t, AlignedAllocator<std::uint32_t>> inference_grid_;
  // bf16 MLP layers (freeze_inference_network), empty when not frozen.
  std::vector<Bf16Matrix> inference_density_, inference_color_;
  // bf16 MLP layers and their transposes for training (freeze_training_network), empty when not frozen.
  std::vector<Bf16Matrix> training_density_, training_color_, training_density_t_, training_color_t_;
};

}  // namespace adf::field
