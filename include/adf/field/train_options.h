#pragma once
// The options of training (trainer.h), apart from the trainer itself: the tools and jobs that
// fill them (adf train, adf run, adf batch) include this header, not the trainer's kernels,
// optimiser state and gradient buffers.
#include <cstdint>

#include "adf/field/adam_options.h"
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
  // Sparse-point depth loss weight (point_depth_loss.h; 0: off): where the scene has sparse
  // points with tracks (a COLMAP model), point_ray_share of the training rays go through a
  // training view's observations of them and pay this weight x their weight away from the point.
  // 0.1 at adf run's 8 minutes (docs/benchmarks.md "Validation"): the can's labels 3x nearer
  // the classical flow (|l-c| 10.2 -> 3.3 px, the floor no longer rendered at its reflections'
  // depth), the fox's valid share 73.5 -> 77.7% at the same warp error; held-out PSNR fox +0.4,
  // can -0.8 dB (its error is in the far walls, which have few points).
  float point_depth_weight = 0.1f;
  float point_ray_share = 1.0f / 16.0f;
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
  // The MLP layers in fp32. Default: bf16 with fp32 sums where the CPU has AVX512-BF16
  // (RadianceField::freeze_training_network; docs/benchmarks.md has its speed and labels).
  bool fp32_mlp = false;
  AdamOptions adam;
  // With `minutes`: stop earlier once the yardstick has plateaued (stop_rule.h). Not with `steps`.
  StopRuleOptions stop;

  void check() const;  // InputError naming the bad option
};

}  // namespace adf::field
