// adf eval --disparity: KITTI disparity PNGs and PFMs paired by name, EPE, D1-all, > 1/2/3 px.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "adf/bake/disparity_io.h"
#include "adf/bake/flow_io.h"
#include "adf/core/error.h"
#include "adf/eval/flow_evaluation.h"
#include "support/test_support.h"

namespace adf::eval {
namespace {

namespace fs = std::filesystem;
using bake::DisparityMap;

DisparityMap constant(int w, int h, float d) {
  DisparityMap m(w, h, false);
  for (float& v : m.disparity_px) v = d;
  return m;
}

// Ground truth 40 px (KITTI PNG, the last of 10 pixels invalid) against predictions (PFM) of
// 40.5 (3 px), 41.5 (3 px), 42.5 (2 px) and 50 (1 px; > 3 px and > 5 % of 40 = 2 px: D1);
// the invalid pixel's prediction (100 px) is not counted.
TEST(DisparityEvaluation, KittiPngAndPfmGiveEpeD1AndShares) {
  const auto dir = test::temp_dir("disp_eval");
  fs::create_directories(dir / "pred");
  fs::create_directories(dir / "gt");
  DisparityMap gt = constant(10, 1, 40.0f);
  gt.valid.assign(10, 1);
  gt.valid[9] = 0;
  bake::write_disparity_kitti_png(dir / "gt" / "000000_10.png", gt);
  DisparityMap pred = constant(10, 1, 40.5f);
  pred.disparity_px = {40.5f, 40.5f, 40.5f, 41.5f, 41.5f, 41.5f, 42.5f, 42.5f, 50.0f, 100.0f};
  bake::write_disparity_pfm(dir / "pred" / "000000_10.pfm", pred);
  bake::write_flow_flo(dir / "pred" / "ignored.flo", bake::FlowField(10, 1, false));  // not a disparity file

  const FlowEvaluation e = evaluate_flow_dirs(dir / "pred", dir / "gt", LabelKind::kDisparity);
  ASSERT_EQ(e.files.size(), 1u);
  EXPECT_EQ(e.overall.valid_pixels, 9u);
  // Exact: the values are multiples of 1/256 px.
  EXPECT_DOUBLE_EQ(e.overall.epe_px, (3 * 0.5 + 3 * 1.5 + 2 * 2.5 + 10.0) / 9.0);
  EXPECT_DOUBLE_EQ(e.overall.fl_all_percent, 100.0 / 9.0);        // D1-all: the 10 px error
  EXPECT_DOUBLE_EQ(100.0 - e.overall.acc_1px_percent, 600.0 / 9.0);  // > 1 px: 1.5, 2.5, 10
  EXPECT_DOUBLE_EQ(100.0 - e.overall.acc_2px_percent, 300.0 / 9.0);  // > 2 px: 2.5, 10
  EXPECT_DOUBLE_EQ(100.0 - e.overall.acc_3px_percent, 100.0 / 9.0);  // > 3 px: 10
  const nlohmann::json j = nlohmann::json::parse(flow_evaluation_json(e));
  EXPECT_EQ(j["kind"], "disparity");
  EXPECT_DOUBLE_EQ(j["overall"]["d1_all_percent"].get<double>(), 100.0 / 9.0);
  EXPECT_DOUBLE_EQ(j["overall"]["above_2px_percent"].get<double>(), 300.0 / 9.0);
  const std::string table = format_flow_table(e);
  EXPECT_NE(table.find("D1-all%"), std::string::npos) << table;
  EXPECT_NE(table.find(">2px%"), std::string::npos) << table;
  // A flow PNG (3 channels) is no disparity file.
  bake::write_flow_kitti_png(dir / "pred" / "000000_10.png", bake::FlowField(10, 1, true));
  fs::remove(dir / "pred" / "000000_10.pfm");
  EXPECT_THROW(evaluate_flow_dirs(dir / "pred", dir / "gt", LabelKind::kDisparity), InputError);
}

}  // namespace
}  // namespace adf::eval
