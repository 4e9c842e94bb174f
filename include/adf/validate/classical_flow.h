#pragma once
// A classical optical flow computed from two real photos alone: the reference `adf validate`
// compares the baked labels with. OpenCV's DIS (Kroeger et al. 2016, dense inverse search with
// variational refinement) on the photos' grey levels, forward (i -> j) and backward (j -> i).
//
// Forward-backward consistency (Sundaram et al. 2010, as UnFlow and most unsupervised flow
// work use it): pixel x of frame i is consistent when
//   |f(x) + b(x + f(x))|^2 <= alpha * (|f(x)|^2 + |b(x + f(x))|^2) + beta
// with b read bilinearly at the target and the target inside frame j. Such pixels are where the
// classical flow is trustworthy enough to compare labels with.
#include <cstdint>
#include <vector>

#include "adf/bake/flow_field.h"
#include "adf/core/image.h"

namespace adf::validate {

struct ClassicalFlowOptions {
  // DIS preset: 0 ultrafast, 1 fast, 2 medium (OpenCV's numbering).
  int preset = 2;
  // Finest pyramid level DIS refines to; -1: the preset's own (medium: 1, half resolution, then
  // variational refinement at full resolution). OpenCV's presets as they ship are the reference:
  // refined to full resolution (0) DIS fits the photos more closely still (on the fox's first
  // held-out pair its warp error fell 9%, to 0.91x the labels'), the yardstick moving with it.
  int finest_scale = -1;
  double fb_alpha = 0.01;    // consistency: relative term
  double fb_beta_px2 = 0.5;  // consistency: absolute term, px^2
  void check() const;        // InputError naming the option
};

struct ClassicalFlow {
  bake::FlowField forward;                // i -> j; valid = the target lies inside frame j
  bake::FlowField backward;               // j -> i; valid likewise
  std::vector<std::uint8_t> consistent;   // per pixel of frame i (forward-backward check above)
};

// frame_i and frame_j: RGB in [0, 1], the same size (InputError otherwise).
ClassicalFlow classical_flow(const ImageF& frame_i, const ImageF& frame_j, const ClassicalFlowOptions& options = {});

// The consistency mask of a forward and a backward flow (exposed for tests).
std::vector<std::uint8_t> forward_backward_consistent(const bake::FlowField& forward, const bake::FlowField& backward,
                                                      double alpha, double beta_px2);

}  // namespace adf::validate
