#include "adf/eval/flow_metrics.h"

#include <cmath>
#include <limits>

#include "adf/core/error.h"

namespace adf::eval {

bool is_fl_outlier(double error_px, double gt_magnitude_px) {
  return error_px > kFlOutlierAbsolutePx && error_px > kFlOutlierRelative * gt_magnitude_px;
}

void FlowErrorCounts::add(const FlowErrorCounts& other) {
  valid_pixels += other.valid_pixels;
  epe_sum_px += other.epe_sum_px;
  outliers += other.outliers;
  below_1px += other.below_1px;
  below_2px += other.below_2px;
  below_3px += other.below_3px;
  below_5px += other.below_5px;
}

FlowErrorCounts count_flow_errors(const bake::FlowField& pred, const bake::FlowField& gt,
                                  const std::string& pred_label, const std::string& gt_label) {
  if (pred.width != gt.width || pred.height != gt.height)
    throw_input_error(pred_label, "size",
                      "expected " + std::to_string(gt.width) + "x" + std::to_string(gt.height) + " as " +
                          gt_label + ", got " + std::to_string(pred.width) + "x" + std::to_string(pred.height));
  FlowErrorCounts counts;
  for (int y = 0; y < gt.height; ++y)
    for (int x = 0; x < gt.width; ++x) {
      if (!gt.is_valid(x, y)) continue;
      const double pu = pred.u(x, y), pv = pred.v(x, y);
      if (!std::isfinite(pu) || !std::isfinite(pv))
        throw_input_error(pred_label, "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")",
                          "expected a finite flow where " + gt_label + " is valid");
      const double gu = gt.u(x, y), gv = gt.v(x, y);
      const double error_px = std::hypot(pu - gu, pv - gv);
      const double magnitude_px = std::hypot(gu, gv);
      ++counts.valid_pixels;
      counts.epe_sum_px += error_px;
      if (is_fl_outlier(error_px, magnitude_px)) ++counts.outliers;
      if (error_px < 1.0) ++counts.below_1px;
      if (error_px < 2.0) ++counts.below_2px;
      if (error_px < 3.0) ++counts.below_3px;
      if (error_px < 5.0) ++counts.below_5px;
    }
  return counts;
}

FlowMetrics metrics_from_counts(const FlowErrorCounts& counts) {
  FlowMetrics m;
  m.valid_pixels = counts.valid_pixels;
  if (counts.valid_pixels == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    m.epe_px = m.fl_all_percent = m.acc_1px_percent = m.acc_2px_percent = m.acc_3px_percent = m.acc_5px_percent = nan;
    return m;
  }
  const double n = static_cast<double>(counts.valid_pixels);
  m.epe_px = counts.epe_sum_px / n;
  m.fl_all_percent = 100.0 * static_cast<double>(counts.outliers) / n;
  m.acc_1px_percent = 100.0 * static_cast<double>(counts.below_1px) / n;
  m.acc_2px_percent = 100.0 * static_cast<double>(counts.below_2px) / n;
  m.acc_3px_percent = 100.0 * static_cast<double>(counts.below_3px) / n;
  m.acc_5px_percent = 100.0 * static_cast<double>(counts.below_5px) / n;
  return m;
}

}  // namespace adf::eval
