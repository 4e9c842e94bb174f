#pragma once
// The field's standard optical-flow metrics (KITTI 2015, Sintel, RAFT's evaluate.py).
//
// Per pixel that is valid in the ground truth (FlowField::is_valid), with e = |f_pred - f_gt|
// (the end-point error, px) and m = |f_gt| (the true magnitude, px):
//  - EPE: the mean of e;
//  - Fl-all: the share of outliers, e > 3 px AND e > 0.05 m (KITTI's definition, both strict:
//    e = 3 px exactly is not an outlier; a zero-magnitude pixel is an outlier when e > 3 px);
//  - 1 / 2 / 3 / 5 px accuracy: the shares with e < 1, e < 2, e < 3, e < 5 px (strict).
// Disparities are compared as the flows (d, 0): e = |d_pred - d_gt|, Fl-all is then KITTI's D1-all
// and 100 - accuracy the "> N px" shares of stereo benchmarks.
// The prediction's own validity mask is not consulted: a dense method's output is judged
// everywhere the ground truth is valid, so a pixel the prediction marks invalid counts with the
// value stored there (a .flo/.pfm "unknown" value of 1e10 then counts as a huge error, as in
// the KITTI devkit, which would fill it). A non-finite predicted value at a valid ground-truth
// pixel is an InputError. Shares are reported in percent.
#include <cstddef>
#include <string>

#include "adf/bake/flow_field.h"

namespace adf::eval {

inline constexpr double kFlOutlierAbsolutePx = 3.0;   // KITTI: error > 3 px ...
inline constexpr double kFlOutlierRelative = 0.05;    // ... and > 5% of the true magnitude

// True when an end-point error is a KITTI Fl outlier for a ground-truth magnitude.
bool is_fl_outlier(double error_px, double gt_magnitude_px);

// Sums over pixels; add() merges two sums (pixel-weighted pooling).
struct FlowErrorCounts {
  std::size_t valid_pixels = 0;
  double epe_sum_px = 0.0;
  std::size_t outliers = 0;
  std::size_t below_1px = 0, below_2px = 0, below_3px = 0, below_5px = 0;
  void add(const FlowErrorCounts& other);
};

// NaN metrics when there are no valid pixels.
struct FlowMetrics {
  std::size_t valid_pixels = 0;
  double epe_px = 0.0;
  double fl_all_percent = 0.0;
  double acc_1px_percent = 0.0, acc_2px_percent = 0.0, acc_3px_percent = 0.0, acc_5px_percent = 0.0;
};

// Sizes must match (InputError naming both labels otherwise); labels name the files in errors.
FlowErrorCounts count_flow_errors(const bake::FlowField& pred, const bake::FlowField& gt,
                                  const std::string& pred_label = "prediction",
                                  const std::string& gt_label = "ground truth");

FlowMetrics metrics_from_counts(const FlowErrorCounts& counts);

}  // namespace adf::eval
