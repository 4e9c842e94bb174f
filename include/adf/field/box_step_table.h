#pragma once
// The step lattice inside the identity box, as a table: where SampleSpacing::step(t, x) has
// x_inf_norm < 1 it depends on t alone, so every ray that starts at the same t0 with the same
// spacing (jitter 0: all inference rays from t_near) steps through the same ray distances
//   T[0] = t0,  T[k + 1] = T[k] + step(T[k], 1)   (float arithmetic, as the marcher's).
// The marcher crosses a run of empty cells by whole steps (advance_box_lattice, one dependent add
// or multiply-add per step: ~250 flat and ~200 cone steps from a camera to a surface on the
// synth scene); with the table it finds the same point by binary search. Bit-identical by
// construction (tested against the loop).
#include <vector>

#include "adf/field/sample_spacing.h"

namespace adf::field {

// The last point of the box's step lattice from t (steps spacing.step(t, 1)) whose step still
// ends before t_stop: the loop, one step at a time.
float advance_box_lattice(float t, float t_stop, const SampleSpacing& spacing);

class BoxStepTable {
 public:
  // Points from t0 while they are below t_max (at most max_points).
  BoxStepTable(float t0, const SampleSpacing& spacing, float t_max = 16.0f, int max_points = 1 << 14);

  // advance_box_lattice(t, t_stop, spacing) when t is a point of this table, the spacing is this
  // table's and the answer lies inside it: writes it to `out` and returns true; else false.
  bool advance(float t, float t_stop, const SampleSpacing& spacing, float& out) const;

  int size() const { return static_cast<int>(t_.size()); }

 private:
  SampleSpacing spacing_;
  std::vector<float> t_;
};

}  // namespace adf::field
