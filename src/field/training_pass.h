#pragma once
// Private to the trainer: one worker's share of a training step, run pass by pass.
//
// A pass:
//  1. draws rays (pixels, jitter, background colour) and marches each through the occupancy
//     grid into ray-contiguous sample arrays (cheap: no network);
//  2. evaluates the network in rounds, wavefront style: every live ray sends its next segment
//     of samples through the training forward (activations kept, one Workspace per round); a
//     ray retires once its transmittance is below the compositor's cut-off or its samples run
//     out. Only samples in front of the cut-off are used, and no sample is evaluated twice (a
//     density-only pre-pass followed by a training forward evaluates the kept ones twice);
//  3. composites each ray over its used samples, takes the photometric (and distortion) loss
//     and its gradient per sample (zero for evaluated samples past the cut-off);
//  4. runs each round's backward into the worker's GradientBuffer.
// All buffers grow to their high-water mark and are reused: no allocation in steady state.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "adf/core/random.h"
#include "adf/core/rays.h"
#include "adf/field/gradient_buffer.h"
#include "adf/field/model.h"
#include "adf/field/radiance_field.h"

namespace adf::field {

struct TrainingPassSettings {
  int first_segment = 64;       // samples per ray in the first round
  int next_segment = 32;        // in every later round
  float transmittance_min = 1e-4f;
  float distortion_weight = 0.0f;
  float inv_rays = 1.0f;        // 1 / rays of the whole step (the loss is a mean over rays)
  bool random_background = false;
  Eigen::Vector3f background = Eigen::Vector3f::Ones();        // fixed background colour
  Eigen::Vector3f scene_background = Eigen::Vector3f::Ones();  // what RGBA images were composited over
};

class TrainingPass {
 public:
  // Marched samples one pass holds (rays are admitted while a full-length ray still fits).
  static constexpr std::int64_t kMarchCapacity = std::int64_t{1} << 16;

  TrainingPass();

  // Trains on rays [0, n_rays) drawn from `pixels` with `rng`, accumulating into `grads`.
  // Returns nothing; loss_sum() and used_samples() accumulate over calls until reset().
  void run(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
           const TrainingPassSettings& settings, GradientBuffer& grads);
  void reset() { loss_sum_ = 0.0, used_samples_ = 0, evaluated_samples_ = 0; }
  double loss_sum() const { return loss_sum_; }             // sum over rays of the MSE
  std::int64_t used_samples() const { return used_samples_; }  // samples in front of the cut-off
  std::int64_t evaluated_samples() const { return evaluated_samples_; }  // through the network

 private:
  struct Round {
    std::vector<std::int64_t> sample;  // marched-sample index of each evaluated sample
    std::vector<Eigen::Vector3f> pos, dir, rgb, dl_drgb;
    std::vector<float> sigma, dl_dsigma;
    Workspace workspace;
  };

  int march_rays(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
                 const TrainingPassSettings& settings);
  void evaluate_rounds(const RadianceField& field, const TrainingPassSettings& settings);
  void composite_and_grad(const TrainingPassSettings& settings);
  void backward(const RadianceField& field, GradientBuffer& grads);

  // Per ray of the pass.
  std::vector<Eigen::Vector3f> targets_, backgrounds_;
  std::vector<std::int64_t> ray_begin_;  // n_rays + 1 offsets into the marched samples
  std::vector<int> used_, evaluated_, live_;
  std::vector<float> optical_depth_;
  // Per marched sample.
  std::vector<float> t_start_, t_end_, position_work_, sigma_, weights_, dl_dsigma_;
  std::vector<float> s_start_, s_end_, dl_dw_;
  std::vector<Eigen::Vector3f> grid_pos_, dirs_, rgb_, dl_drgb_;
  // Per evaluation round (the first n_rounds_ are this pass's).
  std::vector<Round> rounds_;
  int n_rounds_ = 0;

  double loss_sum_ = 0.0;
  std::int64_t used_samples_ = 0;
  std::int64_t evaluated_samples_ = 0;
};

}  // namespace adf::field
