// adf audit on a stereo dataset ("kind": "stereo"): the analytic scene of audit_test_dataset.h is
// a rectified pair (camera j 0.3 to the right of camera i, same K and orientation), written as a
// stereo sample: the left view's disparity d = fx b / Z as its PFM, the masks as the flow pair's.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "adf/audit/dataset_audit.h"
#include "adf/audit/html_report.h"
#include "adf/bake/disparity_io.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "audit/audit_test_dataset.h"
#include "support/test_support.h"

namespace adf::audit {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using S = test::AnalyticScene;

// The flow dataset of the analytic scene turned into a stereo dataset: each entry's keys renamed,
// the baseline added and the disparity written (d = -u of the exact flow, plus error_px on the
// pixels of `wrong`).
fs::path write_stereo_dataset(const fs::path& root, const std::vector<std::size_t>& wrong, float error_px) {
  const fs::path dir = root / "dataset";
  test::write_test_dataset(dir, {test::exact_labels()}, {}, 3);
  test::write_test_scene(root / "scene");
  json m = json::parse(read_text_file(dir / "manifest.json"));
  m["kind"] = "stereo";
  const test::TestLabels labels = test::exact_labels();
  fs::create_directories(dir / "disparity");
  for (json& e : m["pairs"]) {
    const std::string id = e["id"];
    bake::DisparityMap d(S::kWidth, S::kHeight, false);
    for (std::size_t p = 0; p < d.num_pixels(); ++p) d.disparity_px[p] = -labels.flow.uv[2 * p];
    for (std::size_t p : wrong) d.disparity_px[p] += error_px;
    bake::write_disparity_pfm(dir / "disparity" / (id + "_left.pfm"), d);
    json stereo = {{"id", id}, {"width", e["width"]}, {"height", e["height"]}, {"K", e["K_i"]},
                   {"cam_from_world_left", e["cam_from_world_i"]}, {"cam_from_world_right", e["cam_from_world_j"]},
                   {"baseline", S::kBaseline}};
    stereo["files"] = {{"left", e["files"]["frame_i"]}, {"right", e["files"]["frame_j"]},
                       {"disparity_pfm_left", "disparity/" + id + "_left.pfm"}, {"masks", e["files"]["masks"]}};
    e = stereo;
  }
  write_text_atomically(dir / "manifest.json", m.dump(2));
  return dir;
}

TEST(StereoAudit, ExactDisparitiesHaveNoErrorAndTheOccludedWallIsCaughtByAO) {
  const fs::path root = test::temp_dir("stereo_exact");
  const fs::path dataset = write_stereo_dataset(root, {}, 0.0f);
  const DatasetAudit a = audit_dataset(dataset, root / "scene");
  EXPECT_EQ(a.kind, "stereo");
  const LabelMetrics m = label_metrics(a.overall.dataset);
  EXPECT_GT(m.valid_pixels, 0u);
  EXPECT_LT(m.epe_px, 1e-3);  // 1e-3 px: float32 PFM storage and float32 ray-cast depth
  EXPECT_DOUBLE_EQ(m.outlier_percent, 0.0);
  EXPECT_DOUBLE_EQ(m.bad_percent, 0.0);
  EXPECT_DOUBLE_EQ(m.coverage_percent, 100.0);
  // M_occ (AO along the right camera's ray) catches every bad label: the wall hidden behind the
  // square in the right view.
  EXPECT_DOUBLE_EQ(a.overall.detection[0].recall(), 1.0);
  EXPECT_DOUBLE_EQ(a.overall.detection[0].precision(), 1.0);
  EXPECT_GT(a.overall.detection[0].bad, 0u);
  const json j = json::parse(audit_json(a));
  EXPECT_EQ(j["dataset_kind"], "stereo");
  EXPECT_DOUBLE_EQ(j["overall"]["d1_all_percent"].get<double>(), 0.0);
  const std::string table = format_audit_table(a);
  EXPECT_NE(table.find("D1-all %"), std::string::npos) << table;
  EXPECT_NE(table.find("stereo dataset"), std::string::npos) << table;
}

// Ten wall pixels (disparity 3 px) off by 4 px: above 3 px and 5 % of 3 px, so D1 outliers and bad.
TEST(StereoAudit, DisparityErrorsCountAsD1Outliers) {
  const fs::path root = test::temp_dir("stereo_wrong");
  std::vector<std::size_t> wrong;
  for (int x = 12; x < 22; ++x) wrong.push_back(static_cast<std::size_t>(2) * S::kWidth + x);  // row 2: the wall
  const fs::path dataset = write_stereo_dataset(root, wrong, 4.0f);
  const DatasetAudit a = audit_dataset(dataset, root / "scene");
  const LabelCounts& c = a.overall.dataset;
  EXPECT_EQ(c.outliers, 10u);
  EXPECT_EQ(c.above_3px, 10u);
  EXPECT_NEAR(label_metrics(c).outlier_percent, 1000.0 / static_cast<double>(c.scored), 1e-9);
  EXPECT_NEAR(c.epe_sum_px, 40.0, 1e-2);  // 1e-2 px: float32 disparities over ~3000 pixels
}

TEST(StereoAudit, TheReportShowsStereoSamples) {
  const fs::path root = test::temp_dir("stereo_report");
  const fs::path dataset = write_stereo_dataset(root, {}, 0.0f);
  const std::string html = report_html(dataset, {});
  for (const char* text : {"1 stereo samples", "stereo sample 000000", "baseline 0.3000", "left view (image_2/000000_10)",
                           "right view (image_3/000000_10)", "left disparity as the flow (-d, 0)", "disparity px (valid labels)"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  EXPECT_EQ(html.find("frame i ("), std::string::npos);
}

TEST(StereoAudit, StereoEntryWithoutBaselineIsAnInputErrorNamingTheField) {
  const fs::path root = test::temp_dir("stereo_bad");
  const fs::path dataset = write_stereo_dataset(root, {}, 0.0f);
  json m = json::parse(read_text_file(dataset / "manifest.json"));
  m["pairs"][0].erase("baseline");
  write_text_atomically(dataset / "manifest.json", m.dump(2));
  try {
    audit_dataset(dataset, root / "scene");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pairs[0].baseline"), std::string::npos) << e.what();
  }
  m["kind"] = "depth";
  write_text_atomically(dataset / "manifest.json", m.dump(2));
  EXPECT_THROW(audit_dataset(dataset, root / "scene"), InputError);
}

}  // namespace
}  // namespace adf::audit
