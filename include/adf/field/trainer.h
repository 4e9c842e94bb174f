#pragma once
// Training the radiance field on the CPU.
//
// One step: the batch of rays is split into a fixed number of chunks (one per worker thread);
// chunk c draws its rays from the random stream (seed, step, c), marches them through the
// occupancy grid, runs the field forward in rounds until each ray's transmittance is spent
// (training_pass.h), composites, takes the L2 photometric loss (plus the optional distortion
// loss), and runs everything backward into its own GradientBuffer. The buffers are reduced in
// chunk order and Adam takes one step; every occupancy_interval steps the occupancy grid is
// updated from the field. The same seed and thread count give the same loss curve.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "adf/core/rays.h"
#include "adf/core/scene.h"
#include "adf/field/adam.h"
#include "adf/field/model.h"
#include "adf/field/stop_rule.h"

namespace adf::field {

struct TrainOptions {
  std::int64_t steps = 0;          // optimiser steps; 0: run for `minutes`
  double minutes = 0.0;            // wall-clock budget when steps == 0
  std::int64_t target_samples_per_step = 1 << 18;  // instant-ngp's batch of samples
  int max_rays_per_step = 1 << 16;
  int holdout = 0;                 // keep every holdout-th view (index % holdout == 0) out; 0: none
  int holdout_pairs = 0;           // keep two neighbouring photos out of every K (holdout.h); 0: none
  std::uint64_t seed = 0;
  int threads = 0;                 // 0: all cores
  // mip-NeRF 360 distortion loss weight (0: off). 0.01 (mip-NeRF 360's) concentrates each ray's
  // weight on one surface: on the default synth scene it raises held-out PSNR by ~3 dB, brings
  // midpoint depth from 0.66% to 0.25% median error, and cuts samples per rendered ray ~4x
  // (docs/benchmarks.md); 0.1 is too strong (training stalls near 23 dB).
  float distortion_weight = 0.01f;
  // Steps before the distortion loss is switched on: while the occupancy grid is still in
  // warm-up the geometry has not formed, and concentrating the weights that early collapses
  // them onto whatever is in front (a 150-step sphere's mesh ended up 0.47 units off).
  int distortion_start_step = 256;
  // For images with alpha: each training ray composites over its own uniformly random colour
  // (the target re-composited over the same colour), as instant-ngp does, so the field cannot
  // explain transparent pixels with density of the background colour. Off: the scene's fixed
  // background colour.
  bool random_background = true;
  int occupancy_interval = 16;     // steps between occupancy-grid updates
  // No occupancy update before this step: an untrained field has sigma ~ 1 everywhere (optical
  // thickness ~0.003 per step inside the unit box), which the threshold would cull before the
  // field has grown density at its surfaces.
  int occupancy_warmup_steps = 256;
  float t_near = 0.02f;            // working-frame distance where rays start
  AdamOptions adam;
  // With `minutes`: stop earlier once the yardstick has plateaued (stop_rule.h). Not with `steps`.
  StopRuleOptions stop;

  void check() const;  // InputError naming the bad option
};

struct TrainProgress {
  std::int64_t step = 0;
  std::int64_t total_steps = 0;    // 0 when training by time
  double loss = 0.0;               // mean photometric loss of the step (MSE over channels)
  double psnr = 0.0;               // of that MSE
  double samples_per_second = 0.0; // network samples (forward + backward), running average
  double elapsed_seconds = 0.0;
  double eta_seconds = 0.0;
  double rays_per_step = 0.0;
  double samples_per_ray = 0.0;
  double occupied_fraction = 1.0;
  double yardstick_psnr = 0.0;       // the stop rule's latest reading (0 before the first)
  double yardstick_gain_db = 0.0;    // its gain over the window (NaN or 0 before there is one)
};

struct TrainResult {
  std::int64_t steps = 0;
  double train_seconds = 0.0;
  double samples_per_second = 0.0;
  double final_loss = 0.0;
  double final_psnr = 0.0;
  std::int64_t total_samples = 0;      // used: in front of each ray's cut-off (samples_per_second counts these)
  std::int64_t evaluated_samples = 0;  // through the network, including those past the cut-off in a ray's last round
  std::vector<double> loss_curve;  // per step
  StopReason stop_reason = StopReason::Steps;
  bool yardstick_held_out = false;     // the readings are held-out PSNR (else the training loss's)
  std::vector<StopReading> readings;   // of the yardstick, at each check (stop_rule.h)
  double probe_seconds = 0.0;          // spent rendering the held-out probe (within train_seconds)
};

class Trainer {
 public:
  // scene must have its images loaded; the model is created from `config` and the scene.
  Trainer(const Scene& scene, const FieldConfig& config, const TrainOptions& options);
  ~Trainer();

  // One optimiser step; returns the step's mean MSE.
  double step();
  // Runs until options.steps, or options.minutes or an earlier plateau (options.stop); progress is
  // called about once a second.
  TrainResult train(const std::function<void(const TrainProgress&)>& progress = {});

  Model& model() { return *model_; }
  const std::vector<int>& training_views() const { return train_views_; }
  const std::vector<int>& holdout_views() const { return holdout_views_; }

 private:
  struct Chunk;
  void update_occupancy();

  const Scene& scene_;
  TrainOptions options_;
  std::unique_ptr<Model> model_;
  std::vector<int> train_views_, holdout_views_;
  std::unique_ptr<TrainingPixels> pixels_;
  std::unique_ptr<HeldOutProbe> probe_;
  std::unique_ptr<Adam> adam_;
  std::vector<std::unique_ptr<Chunk>> chunks_;
  std::vector<GradientBuffer> buffers_;
  Gradients gradients_;
  double samples_per_ray_estimate_ = 256.0;
  std::int64_t total_samples_ = 0;
  std::int64_t total_evaluated_ = 0;
  std::int64_t step_samples_ = 0;
  int step_rays_ = 0;
};

}  // namespace adf::field
