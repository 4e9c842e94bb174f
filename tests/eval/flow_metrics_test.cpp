#include "adf/eval/flow_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "adf/core/error.h"

namespace adf::eval {
namespace {

using bake::FlowField;

TEST(FlMetric, OutlierDefinitionEdgeCases) {
  EXPECT_FALSE(is_fl_outlier(3.0, 0.0));      // exactly 3 px: not above 3 px
  EXPECT_TRUE(is_fl_outlier(3.0001, 0.0));    // zero magnitude: any error > 3 px
  EXPECT_FALSE(is_fl_outlier(2.0, 0.0));
  EXPECT_FALSE(is_fl_outlier(4.0, 100.0));    // > 3 px but < 5% of 100 px
  EXPECT_FALSE(is_fl_outlier(5.0, 100.0));    // exactly 5%: not above it
  EXPECT_TRUE(is_fl_outlier(5.5, 100.0));
  EXPECT_FALSE(is_fl_outlier(3.0, 40.0));     // above 5% of 40 px (2 px), but not above 3 px
  EXPECT_TRUE(is_fl_outlier(3.5, 40.0));      // 3.5 > 3 and 3.5 > 2
}

// One row of pixels, each with a chosen end-point error, and one invalid ground-truth pixel.
TEST(FlowMetrics, ConstructedFieldGivesKnownValues) {
  FlowField gt(6, 1, true), pred(6, 1, false);
  // pixel: gt (u, v), pred (u, v), error, magnitude, outlier?
  gt.set(0, 0, 1.0f, 0.0f), pred.set(0, 0, 1.0f, 0.0f);        // e = 0
  gt.set(1, 0, 0.0f, 0.0f), pred.set(1, 0, 3.0f, 0.0f);        // e = 3 exactly, m = 0: inlier
  gt.set(2, 0, 0.0f, 0.0f), pred.set(2, 0, 3.0f, 4.0f);        // e = 5, m = 0: outlier
  gt.set(3, 0, 100.0f, 0.0f), pred.set(3, 0, 100.0f, 4.0f);    // e = 4, m = 100: 4 < 5, inlier
  gt.set(4, 0, 0.0f, 30.0f), pred.set(4, 0, 0.0f, 30.5f);      // e = 0.5
  gt.set(5, 0, 7.0f, 7.0f), pred.set(5, 0, 1000.0f, 1000.0f);  // huge error, GT invalid: excluded
  gt.valid[5] = 0;
  const FlowErrorCounts counts = count_flow_errors(pred, gt);
  EXPECT_EQ(counts.valid_pixels, 5u);
  EXPECT_EQ(counts.outliers, 1u);
  EXPECT_EQ(counts.below_1px, 2u);  // 0 and 0.5
  EXPECT_EQ(counts.below_3px, 2u);  // 3 exactly is not below 3
  EXPECT_EQ(counts.below_5px, 4u);  // 5 exactly is not below 5
  const FlowMetrics m = metrics_from_counts(counts);
  // 1e-12: sums of five exactly representable errors in double
  EXPECT_NEAR(m.epe_px, (0.0 + 3.0 + 5.0 + 4.0 + 0.5) / 5.0, 1e-12);
  EXPECT_NEAR(m.fl_all_percent, 20.0, 1e-12);
  EXPECT_NEAR(m.acc_1px_percent, 40.0, 1e-12);
  EXPECT_NEAR(m.acc_3px_percent, 40.0, 1e-12);
  EXPECT_NEAR(m.acc_5px_percent, 80.0, 1e-12);
}

TEST(FlowMetrics, PredictionMaskIsIgnoredAndItsValuesCount) {
  FlowField gt(2, 1, false), pred(2, 1, true);
  pred.set(0, 0, 10.0f, 0.0f);
  pred.valid[0] = 0;  // the prediction calls it invalid: it still counts with its value
  const FlowMetrics m = metrics_from_counts(count_flow_errors(pred, gt));
  EXPECT_EQ(m.valid_pixels, 2u);
  EXPECT_NEAR(m.epe_px, 5.0, 1e-12);  // 1e-12: (10 + 0) / 2 exactly
  EXPECT_NEAR(m.fl_all_percent, 50.0, 1e-12);
}

TEST(FlowMetrics, PoolingIsPixelWeighted) {
  FlowErrorCounts a, b;
  a.valid_pixels = 1, a.epe_sum_px = 10.0, a.outliers = 1;
  b.valid_pixels = 3, b.epe_sum_px = 0.0, b.below_1px = b.below_3px = b.below_5px = 3;
  a.add(b);
  const FlowMetrics m = metrics_from_counts(a);
  EXPECT_DOUBLE_EQ(m.epe_px, 2.5);
  EXPECT_DOUBLE_EQ(m.fl_all_percent, 25.0);
  EXPECT_DOUBLE_EQ(m.acc_1px_percent, 75.0);
}

TEST(FlowMetrics, NoValidPixelsGivesNan) {
  FlowField gt(2, 2, true), pred(2, 2, false);
  for (auto& v : gt.valid) v = 0;
  const FlowMetrics m = metrics_from_counts(count_flow_errors(pred, gt));
  EXPECT_EQ(m.valid_pixels, 0u);
  EXPECT_TRUE(std::isnan(m.epe_px));
  EXPECT_TRUE(std::isnan(m.fl_all_percent));
}

TEST(FlowMetrics, SizeMismatchAndNonFiniteAreInputErrors) {
  FlowField gt(4, 3, false), pred(3, 4, false);
  try {
    count_flow_errors(pred, gt, "pred/a.flo", "gt/a.png");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("pred/a.flo"), std::string::npos) << msg;
    EXPECT_NE(msg.find("gt/a.png"), std::string::npos) << msg;
    EXPECT_NE(msg.find("4x3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("3x4"), std::string::npos) << msg;
  }
  FlowField pred_nan(4, 3, false);
  pred_nan.set(2, 1, std::numeric_limits<float>::quiet_NaN(), 0.0f);
  EXPECT_THROW(count_flow_errors(pred_nan, gt), InputError);
}

}  // namespace
}  // namespace adf::eval
