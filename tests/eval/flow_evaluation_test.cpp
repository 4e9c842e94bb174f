#include "adf/eval/flow_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "adf/bake/flow_io.h"
#include "adf/core/error.h"
#include "adf/eval/flow_files.h"
#include "support/test_support.h"

namespace adf::eval {
namespace {

using bake::FlowField;
namespace fs = std::filesystem;

FlowField constant_flow(int w, int h, float u, float v) {
  FlowField f(w, h, false);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) f.set(x, y, u, v);
  return f;
}

// Three 4x3 pairs in every mix of formats (values multiples of 1/64 px, exact in KITTI PNG):
//  000000_10: pred .png (1.5, 2) vs gt .flo (0, 0): e = 2.5 everywhere, no outlier;
//  000001_10: pred .flo vs gt .pfm (10, 0): half the pixels e = 4 (> 3 px, > 0.5 px): outliers;
//  000002_10: pred .pfm (67.5, 0) vs gt .png (64, 0) with half the pixels invalid: e = 3.5 >
//             3.2 px (5% of 64): outliers; the invalid half has e = 64 and is excluded.
void write_mixed_pairs(const fs::path& pred, const fs::path& gt) {
  fs::create_directories(pred);
  fs::create_directories(gt);
  bake::write_flow_kitti_png(pred / "000000_10.png", constant_flow(4, 3, 1.5f, 2.0f));
  bake::write_flow_flo(gt / "000000_10.flo", constant_flow(4, 3, 0.0f, 0.0f));

  FlowField pred1 = constant_flow(4, 3, 10.0f, 0.0f);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 2; ++y)
      if ((x + 4 * y) < 6) pred1.set(x, y, 10.0f, 4.0f);
  bake::write_flow_flo(pred / "000001_10.flo", pred1);
  bake::write_flow_pfm(gt / "000001_10.pfm", constant_flow(4, 3, 10.0f, 0.0f));

  FlowField pred2 = constant_flow(4, 3, 67.5f, 0.0f);
  FlowField gt2 = constant_flow(4, 3, 64.0f, 0.0f);
  gt2.ensure_valid_mask();
  for (int y = 0; y < 3; ++y)
    for (int x = 2; x < 4; ++x) {
      gt2.valid[gt2.index(x, y)] = 0;
      pred2.set(x, y, 0.0f, 0.0f);
    }
  bake::write_flow_pfm(pred / "000002_10.pfm", pred2);
  bake::write_flow_kitti_png(gt / "000002_10.png", gt2);
  std::ofstream(gt / "README.txt") << "not a flow file: ignored\n";
}

std::string input_error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

// 1e-9: every error is a small sum of exactly representable values
constexpr double kTol = 1e-9;

TEST(FlowEvaluation, MixedFormatsArePairedByNameAndScored) {
  const fs::path dir = test::temp_dir("eval_mixed");
  write_mixed_pairs(dir / "pred", dir / "gt");
  const FlowEvaluation ev = evaluate_flow_dirs(dir / "pred", dir / "gt");
  ASSERT_EQ(ev.files.size(), 3u);
  EXPECT_EQ(ev.files[0].name, "000000_10");
  EXPECT_EQ(ev.files[0].pred.extension(), ".png");
  EXPECT_EQ(ev.files[0].gt.extension(), ".flo");
  EXPECT_NEAR(ev.files[0].metrics.epe_px, 2.5, kTol);
  EXPECT_NEAR(ev.files[0].metrics.fl_all_percent, 0.0, kTol);
  EXPECT_NEAR(ev.files[0].metrics.acc_3px_percent, 100.0, kTol);
  EXPECT_NEAR(ev.files[1].metrics.epe_px, 2.0, kTol);
  EXPECT_NEAR(ev.files[1].metrics.fl_all_percent, 50.0, kTol);
  EXPECT_EQ(ev.files[2].metrics.valid_pixels, 6u);
  EXPECT_NEAR(ev.files[2].metrics.epe_px, 3.5, kTol);
  EXPECT_NEAR(ev.files[2].metrics.fl_all_percent, 100.0, kTol);

  // Pixel-weighted: 30 pixels, EPE sum 30 + 24 + 21 = 75, outliers 0 + 6 + 6.
  EXPECT_EQ(ev.overall.valid_pixels, 30u);
  EXPECT_NEAR(ev.overall.epe_px, 2.5, kTol);
  EXPECT_NEAR(ev.overall.fl_all_percent, 40.0, kTol);
  EXPECT_NEAR(ev.overall.acc_1px_percent, 20.0, kTol);
  EXPECT_NEAR(ev.overall.acc_3px_percent, 60.0, kTol);
  EXPECT_NEAR(ev.overall.acc_5px_percent, 100.0, kTol);
  EXPECT_NEAR(ev.mean_file_epe_px, (2.5 + 2.0 + 3.5) / 3.0, kTol);

  const std::string table = format_flow_table(ev);
  EXPECT_NE(table.find("000002_10"), std::string::npos) << table;
  EXPECT_NE(table.find("40.00"), std::string::npos) << table;

  const nlohmann::json j = nlohmann::json::parse(flow_evaluation_json(ev));
  EXPECT_EQ(j["kind"], "flow");
  EXPECT_EQ(j["files"].size(), 3u);
  EXPECT_NEAR(j["overall"]["fl_all_percent"].get<double>(), 40.0, kTol);
  EXPECT_NEAR(j["mean_file_epe_px"].get<double>(), 8.0 / 3.0, kTol);
  EXPECT_EQ(j["files"][2]["valid_pixels"], 6);
}

TEST(FlowEvaluation, UnpairedFilesAreNamed) {
  const fs::path dir = test::temp_dir("eval_unpaired");
  write_mixed_pairs(dir / "pred", dir / "gt");
  bake::write_flow_flo(dir / "pred" / "000007_10.flo", constant_flow(4, 3, 0.0f, 0.0f));
  std::string msg = input_error_message([&] { evaluate_flow_dirs(dir / "pred", dir / "gt"); });
  EXPECT_NE(msg.find("000007_10.flo"), std::string::npos) << msg;

  fs::remove(dir / "pred" / "000007_10.flo");
  fs::remove(dir / "pred" / "000001_10.flo");
  msg = input_error_message([&] { evaluate_flow_dirs(dir / "pred", dir / "gt"); });
  EXPECT_NE(msg.find("000001_10.pfm"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no prediction"), std::string::npos) << msg;
}

TEST(FlowEvaluation, SizeMismatchNamesBothFiles) {
  const fs::path dir = test::temp_dir("eval_size");
  write_mixed_pairs(dir / "pred", dir / "gt");
  bake::write_flow_flo(dir / "pred" / "000001_10.flo", constant_flow(5, 3, 0.0f, 0.0f));
  const std::string msg = input_error_message([&] { evaluate_flow_dirs(dir / "pred", dir / "gt"); });
  EXPECT_NE(msg.find("000001_10.flo"), std::string::npos) << msg;
  EXPECT_NE(msg.find("000001_10.pfm"), std::string::npos) << msg;
  EXPECT_NE(msg.find("5x3"), std::string::npos) << msg;
}

TEST(FlowEvaluation, DuplicateNamesAndEmptyOrMissingFoldersAreInputErrors) {
  const fs::path dir = test::temp_dir("eval_dup");
  write_mixed_pairs(dir / "pred", dir / "gt");
  bake::write_flow_flo(dir / "pred" / "000000_10.flo", constant_flow(4, 3, 0.0f, 0.0f));
  const std::string msg = input_error_message([&] { list_flow_files(dir / "pred"); });
  EXPECT_NE(msg.find("000000_10.flo"), std::string::npos) << msg;
  EXPECT_NE(msg.find("000000_10.png"), std::string::npos) << msg;
  fs::create_directories(dir / "empty");
  EXPECT_THROW(list_flow_files(dir / "empty"), InputError);
  EXPECT_THROW(list_flow_files(dir / "absent"), InputError);
}

TEST(FlowFiles, ExtensionsAreMatchedCaseInsensitively) {
  EXPECT_TRUE(is_flow_file("a/b.FLO"));
  EXPECT_TRUE(is_flow_file("b.Pfm"));
  EXPECT_TRUE(is_flow_file("b.png"));
  EXPECT_FALSE(is_flow_file("b.exr"));
  EXPECT_FALSE(is_flow_file("flo"));
}

}  // namespace
}  // namespace adf::eval
