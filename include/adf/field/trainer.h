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
#include <limits>
#include <memory>
#include <vector>

#include "adf/core/rays.h"
#include "adf/core/scene.h"
#include "adf/field/adam.h"
#include "adf/field/model.h"
#include "adf/field/stop_rule.h"
#include "adf/field/train_options.h"

namespace adf::field {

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
  // The stop rule's latest reading (stop_rule.h; train_psnr 0 before the first) and its larger
  // yardstick gain over the window (NaN before there is one).
  StopReading reading;
  double yardstick_gain_db = std::numeric_limits<double>::quiet_NaN();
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
  bool yardstick_held_out = false;     // the held-out PSNR is a yardstick too (views are held out)
  std::vector<StopReading> readings;   // at each check of a timed run (stop_rule.h), with the rule off too
  double probe_seconds = 0.0;          // spent rendering the held-out probe (within train_seconds)
  bool bf16_mlp = false;               // the MLP layers trained in bf16 (TrainOptions::fp32_mlp off, CPU support)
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
  // Observations of sparse points by training views (the point-depth loss's rays; 0 without).
  std::int64_t point_observations() const { return pixels_->num_point_observations(); }

 private:
  struct Chunk;
  void update_occupancy();

  const Scene& scene_;
  TrainOptions options_;
  // The MLP layers train in bf16 (options_.fp32_mlp off and RadianceField::training_network_supported).
  bool bf16_mlp_ = false;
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
