#include "adf/field/box_step_table.h"

#include <algorithm>

namespace adf::field {

// Bit-identical to taking the steps one at a time: each branch only leaves out the clamps of
// SampleSpacing::step that cannot bind in it, so that the inner loops carry one add (flat steps)
// or one multiply-add pair (cone steps) from step to step.
float advance_box_lattice(float t, float t_stop, const SampleSpacing& s) {
  const float flat = std::clamp(s.contracted_dt, s.dt_min, s.dt_max);  // step(t, 1) while t * cone <= contracted_dt
  for (;;) {
    const float cone = t * s.cone_angle;
    if (cone <= s.contracted_dt) {
      if (!(t + flat < t_stop)) return t;
      t += flat;
      while (t + flat < t_stop && t * s.cone_angle <= s.contracted_dt) t += flat;
    } else if (cone >= s.dt_min && cone <= s.dt_max) {
      if (!(t + cone < t_stop)) return t;
      t += cone;
      // The cone step only grows with t: it stays above contracted_dt and dt_min.
      for (float dt = t * s.cone_angle; dt <= s.dt_max && t + dt < t_stop; dt = t * s.cone_angle) t += dt;
    } else {
      const float dt = std::clamp(cone, s.dt_min, s.dt_max);
      if (!(t + dt < t_stop)) return t;
      t += dt;
    }
  }
}

BoxStepTable::BoxStepTable(float t0, const SampleSpacing& spacing, float t_max, int max_points) : spacing_(spacing) {
  t_.push_back(t0);
  while (t_.back() < t_max && static_cast<int>(t_.size()) < max_points) t_.push_back(t_.back() + spacing.step(t_.back(), 1.0f));
}

bool BoxStepTable::advance(float t, float t_stop, const SampleSpacing& spacing, float& out) const {
  if (!(spacing == spacing_)) return false;
  const auto at = std::lower_bound(t_.begin(), t_.end(), t);
  if (at == t_.end() || *at != t) return false;  // not a point of this lattice
  // The loop stops at the first point T[j] (j >= k) whose next point T[j + 1] is not below t_stop.
  const auto next = std::lower_bound(at + 1, t_.end(), t_stop);
  if (next == t_.end()) return false;  // the answer may lie past the table
  out = *(next - 1);
  return true;
}

}  // namespace adf::field
