#pragma once
// Private to the trainer: one worker's share of a training step, run pass by pass.
//
// A pass:
//  1. admits rays (pixels, jitter, background colour), as many as the pass's sample budget
//     holds at the expected samples per ray;
//  2. marches and evaluates them in rounds, wavefront style: every live ray marches its next
//     samples from where its march stopped (march_ray_segment resumes exactly) and sends them
//     through the training forward (activations kept, one Workspace per round); a ray retires
//     once its transmittance is below the compositor's cut-off or its samples run out. A ray is
//     thus marched only as far as it is evaluated (marching whole rays through the occupancy
//     grid cost ~15% of a late training step, for samples far behind the surface), each round
//     asks for what the last round's optical-depth rate says is left (round_size.h), so few
//     samples past the cut-off are evaluated, and no sample is evaluated twice;
//  3. lays the evaluated samples out ray by ray, composites each ray over its used samples,
//     takes the photometric (and distortion) loss and its gradient per sample (zero for
//     evaluated samples past the cut-off);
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
#include "adf/field/ray_marcher.h"
#include "adf/field/workspace.h"

namespace adf::field {

struct TrainingPassSettings {
  int first_segment = 64;       // samples per ray in the first round
  // Every later round is sized by the ray's optical-depth rate within [min, max]. The trainer
  // sets max to samples per ray / 8 within [8, 64]: 8 once rays stop at surfaces (on the
  // 5-minute synth run 88% of evaluated samples were used with 8, 85% with 16, 81% with 32, and
  // 8 gave the most used samples/s), up to 64 while the occupancy grid is still full and rays
  // march ~690 samples (rounds of 8 made the warm-up steps ~80 rounds long: 1.2x slower, AVX2).
  int max_segment = 8;
  int min_segment = 4;
  float expected_samples_per_ray = 64.0f;  // admission: rays per pass = budget / this
  float transmittance_min = 1e-4f;
  float distortion_weight = 0.0f;
  // Sparse-point depth (TrainOptions::point_depth_weight): this share of the rays goes through
  // the projections of sparse points (TrainingPixels::sample_point) and adds, besides their
  // photometric loss, point_depth_weight x the robust cost of their weight away from the point.
  float point_ray_share = 0.0f;
  float point_depth_weight = 0.0f;
  float inv_rays = 1.0f;        // 1 / rays of the whole step (the loss is a mean over rays)
  bool random_background = false;
  Eigen::Vector3f background = Eigen::Vector3f::Ones();        // fixed background colour
  Eigen::Vector3f scene_background = Eigen::Vector3f::Ones();  // what RGBA images were composited over
};

class TrainingPass {
 public:
  // Samples a pass expects to evaluate (rays are admitted at 1.5x the expected samples per ray;
  // rays that need more still get them: the buffers grow).
  static constexpr std::int64_t kPassSamples = std::int64_t{1} << 16;

  TrainingPass() = default;

  // Trains on rays [0, n_rays) drawn from `pixels` with `rng`, accumulating into `grads`.
  // Returns nothing; loss_sum() and used_samples() accumulate over calls until reset().
  void run(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
           const TrainingPassSettings& settings, GradientBuffer& grads);
  void reset() { loss_sum_ = 0.0, used_samples_ = 0, evaluated_samples_ = 0; }
  double loss_sum() const { return loss_sum_; }             // sum over rays of the MSE
  std::int64_t used_samples() const { return used_samples_; }  // samples in front of the cut-off
  std::int64_t evaluated_samples() const { return evaluated_samples_; }  // through the network

 private:
  // One admitted ray's march and shading state.
  struct PassRay {
    Eigen::Vector3f origin = Eigen::Vector3f::Zero(), dir = Eigen::Vector3f::UnitZ();  // working frame
    RayMarchCursor cursor;
    float jitter = 0.0f;          // of the first step
    float t_point = 0.0f;         // distance to the sparse point the ray goes through (0: none)
    float optical_depth = 0.0f;   // over the samples evaluated so far
    int evaluated = 0;            // samples marched and evaluated
    int used = 0;                 // in front of the cut-off (valid once retired)
    int room = 0;                 // samples asked for in the current round
    int first = 0, count = 0;     // this round's samples: [first, first + count) of the round
  };
  struct Round {
    std::int64_t n = 0;                // samples of this round
    std::vector<int> ray;              // pass ray of each sample
    std::vector<std::int64_t> sample;  // its index in the ray-major arrays (set after the rounds)
    std::vector<float> t_start, t_end, position_work;
    std::vector<Eigen::Vector3f> pos, dir, rgb, dl_drgb;
    std::vector<float> sigma, dl_dsigma;
    Workspace workspace;
  };

  int admit_rays(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
                 const TrainingPassSettings& settings);
  // Marches one round of every live ray into `round`; returns its number of samples.
  std::int64_t march_round(const Model& model, Round& round);
  void evaluate_rounds(const Model& model, const TrainingPassSettings& settings);
  void lay_out_by_ray();
  void composite_and_grad(const TrainingPassSettings& settings);
  void backward(const RadianceField& field, GradientBuffer& grads);

  // Per ray of the pass.
  std::vector<PassRay> rays_;
  std::vector<Eigen::Vector3f> targets_, backgrounds_;
  std::vector<int> live_;
  std::vector<std::int64_t> ray_begin_;  // n_rays + 1 offsets into the ray-major arrays
  // Per evaluated sample, ray-major (laid out after the rounds).
  std::vector<float> t_start_, t_end_, sigma_, weights_, dl_dsigma_;
  std::vector<float> s_start_, s_end_, dl_dw_;
  std::vector<Eigen::Vector3f> rgb_, dl_drgb_;
  std::vector<std::int64_t> fill_;
  // Per evaluation round (the first n_rounds_ are this pass's).
  std::vector<Round> rounds_;
  int n_rounds_ = 0;

  double loss_sum_ = 0.0;
  std::int64_t used_samples_ = 0;
  std::int64_t evaluated_samples_ = 0;
};

}  // namespace adf::field
