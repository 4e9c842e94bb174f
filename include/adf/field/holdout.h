#pragma once
// Which views training keeps out: every K-th view (held-out PSNR) and pairs of neighbouring
// photos (`adf validate`: labels baked between two photos the field never saw, checked by
// warping one real photo onto the other).
//
// Pairs (`holdout_pairs` = K >= 4): the views in capture order (their names in natural order,
// digit runs compared as numbers: frame_9 < frame_10) are cut into blocks of K, and block b's
// middle view i = order[bK + K/2 - 1] (when order[bK + K/2] exists too) is paired with its
// nearest neighbour j: the view whose image moves least from i's, at least kMinPairMotionPx.
// The motion of j against i is estimated from the poses alone: a 5x5 grid of i's pixels (10% to
// 90% of the image) is put on the plane through the scene's focus point facing camera i (depth
// z = the focus's depth in camera i), projected into camera j, and the median displacement is
// the estimate, in pixels. It is exact for a planar scene at the focus depth and, unlike a sum
// of rotation angle and parallax, knows that orbiting the focus moves the image little. For a
// video or a walk around the scene this is a neighbouring frame; where names do not follow the
// camera path (several cameras interleaved, a shuffled folder) it still is the nearest view.
// A view belongs to at most one pair; a pair whose j is i's successor in capture order is marked
// consecutive.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "adf/core/pose.h"

namespace adf::field {

// Pairs that move less than this (estimated) are not chosen while a view moving more is
// available: below it, flow validation measures little (zero flow is nearly as good).
inline constexpr double kMinPairMotionPx = 3.0;

struct HoldoutPair {
  int i = -1, j = -1;          // view indices (frame i, frame j of the validation pair)
  bool consecutive = false;    // j is i's successor in capture order
  double motion_px = 0.0;      // the estimated motion above
  bool operator==(const HoldoutPair&) const = default;
};

struct HoldoutSelection {
  std::vector<bool> held_out;       // one per view
  std::vector<HoldoutPair> pairs;   // in capture order
};

struct HoldoutViews {
  std::vector<std::string> names;        // in the scene's order
  std::vector<Rigid3d> cam_from_world;   // one per view
  std::vector<double> focal_px;          // one per view (its camera's, at the training resolution)
  std::vector<Eigen::Vector2d> size_px;  // one per view: width, height (principal point at the centre)
  Eigen::Vector3d focus_world = Eigen::Vector3d::Zero();  // the scene's focus point
};

// holdout: every holdout-th view index (index % holdout == 0) is held out (0: none);
// holdout_pairs: K as above (0: none). InputError unless holdout is 0 or >= 2 and holdout_pairs
// is 0 or >= 4.
HoldoutSelection select_holdout(const HoldoutViews& views, int holdout, int holdout_pairs);

// The estimated motion of view j against view i above, px (a grid point behind camera j counts
// as moving infinitely far).
double estimated_motion_px(const HoldoutViews& views, int i, int j);

// Natural order of names (digit runs compared by value, then the text): a < b.
bool natural_less(const std::string& a, const std::string& b);

}  // namespace adf::field
