// `adf train --downscale auto` picks the factor its comment promises; `--snapshot-minutes`: each snapshot is a model folder of its own that loads, taken
// during training (fewer or as many steps as the final model), and bad lists are refused with a
// one-line error naming the option.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "adf/app/train_job.h"
#include "adf/field/model.h"
#include "adf_process.h"

namespace adf::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(AutoDownscale, LeavesAtMostTheBudgetOfPixelsWithTheSmallestFactor) {
  EXPECT_EQ(app::auto_downscale(1920, 1080), 4);  // 480x270
  EXPECT_EQ(app::auto_downscale(1080, 1920), 4);
  EXPECT_EQ(app::auto_downscale(1280, 720), 3);   // 426x240
  EXPECT_EQ(app::auto_downscale(800, 533), 2);    // 400x266
  EXPECT_EQ(app::auto_downscale(400, 300), 1);
  EXPECT_EQ(app::auto_downscale(64, 48), 1);
  for (int w : {500, 1000, 3000, 4032})
    for (int h : {375, 750, 2250, 3024}) {
      const int d = app::auto_downscale(w, h);
      EXPECT_LE(static_cast<long>(w / d) * (h / d), app::kAutoDownscalePixels) << w << "x" << h;
      if (d > 1) {
        EXPECT_GT(static_cast<long>(w / (d - 1)) * (h / (d - 1)), app::kAutoDownscalePixels) << w << "x" << h;
      }
    }
}

class TrainCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("train_cli"));
    const AdfResult r = run_adf({"synth", (*dir_ / "scene").string(), "--views", "8", "--width", "64", "--height",
                                 "48", "--samples", "1"},
                                *dir_ / "synth.log");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path* dir_;
};
fs::path* TrainCli::dir_ = nullptr;

TEST_F(TrainCli, SnapshotsAreModelFoldersTakenDuringTraining) {
  const fs::path model = *dir_ / "model";
  // Minutes this small are past by the first progress report, so both snapshots are taken.
  const AdfResult r = run_adf({"train", (*dir_ / "scene").string(), "--out", model.string(), "--steps", "40",
                               "--batch-samples", "8192", "--snapshot-minutes", "0.0001,0.0002"},
                              *dir_ / "train.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json final_metrics = json::parse(file_text(model / "metrics.json"));
  for (const char* name : {"0.0001min", "0.0002min"}) {
    const fs::path snapshot = model / "snapshots" / name;
    ASSERT_TRUE(fs::exists(snapshot / "metrics.json")) << snapshot;
    const json metrics = json::parse(file_text(snapshot / "metrics.json"));
    EXPECT_GE(metrics["steps"].get<int>(), 1);
    EXPECT_LE(metrics["steps"].get<int>(), final_metrics["steps"].get<int>());
    EXPECT_GE(metrics["train_seconds"].get<double>(), 60.0 * metrics["snapshot_minutes"].get<double>());
    const field::Model loaded = field::load_model(snapshot);
    EXPECT_EQ(loaded.steps, metrics["steps"].get<int>());
    EXPECT_EQ(loaded.views.size(), 8u);
  }
}

TEST_F(TrainCli, SnapshotMinutesMustAscend) {
  const AdfResult r = run_adf({"train", (*dir_ / "scene").string(), "--out", (*dir_ / "bad").string(), "--steps",
                               "5", "--snapshot-minutes", "2,1"},
                              *dir_ / "bad.log");
  EXPECT_EQ(r.exit_code, 2) << r.output;  // bad input (tools/adf/main.cpp)
  EXPECT_NE(r.output.find("--snapshot-minutes: expected ascending minutes > 0"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(*dir_ / "bad" / "model.adf"));
}

TEST_F(TrainCli, AutoDownscaleIsTheDefaultAndIsRecorded) {
  // 640x480 is 307200 pixels: auto halves it; the 64x48 scene of the fixture stays at full size.
  const fs::path scene = *dir_ / "scene640";
  AdfResult r = run_adf({"synth", scene.string(), "--views", "4", "--width", "640", "--height", "480", "--samples",
                         "1"},
                        *dir_ / "synth640.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path model = *dir_ / "model640";
  r = run_adf({"train", scene.string(), "--out", model.string(), "--steps", "2", "--batch-samples", "4096"},
              *dir_ / "train640.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("4 views at 320x240 (downscale 2, auto"), std::string::npos) << r.output;
  EXPECT_EQ(json::parse(file_text(model / "metrics.json"))["downscale"], 2);
  EXPECT_EQ(field::load_model(model).downscale, 2);
}

}  // namespace
}  // namespace adf::test
