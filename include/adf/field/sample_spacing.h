#pragma once
// Step sizes along a ray (working-frame units, t_ray).
//
//   dt(t, x) = clamp(max(t * cone_angle, contracted_dt * max(|x|_inf, 1)^2), dt_min, dt_max)
//
//  - dt_min: the finest step, sqrt(3) * 2 / 1024: instant-ngp's sqrt(3)/1024 for a unit cube,
//    scaled to the identity box [-1,1]^3 (side 2). About 590 steps cross the unit ball.
//  - cone_angle: growth with distance, as instant-ngp/nerfacc (1/256 for unbounded scenes).
//  - contracted_dt: beyond the unit box the contraction squeezes the dominant axis by
//    1/|x|_inf^2 (contraction.h), so cone-angle steps would oversample the background by a
//    factor ~t. This term keeps the step, measured in the contracted cube, at least
//    contracted_dt: samples are then about uniform in contracted distance (as mip-NeRF 360's
//    disparity sampling), ~300 of them over the whole background shell with the default.
//  - dt_max: an upper bound on a single step.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace adf::field {

struct SampleSpacing {
  float dt_min = 1.7320508f * 2.0f / 1024.0f;
  float cone_angle = 1.0f / 256.0f;
  float contracted_dt = 1.7320508f * 2.0f / 1024.0f;
  float dt_max = 1e4f;

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
  bool operator==(const SampleSpacing&) const = default;

  // Step at ray distance t whose start point has L-infinity norm x_inf_norm.
  float step(float t, float x_inf_norm) const {
    const float m = std::max(x_inf_norm, 1.0f);
    return std::clamp(std::max(t * cone_angle, contracted_dt * m * m), dt_min, dt_max);
  }
  // Position-only part of step() (cone term dropped): the step length the occupancy grid
  // uses to turn a density into an optical thickness at a point.
  float reference_step(float x_inf_norm) const { return step(0.0f, x_inf_norm); }
};

}  // namespace adf::field
