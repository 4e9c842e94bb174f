// `adf train --snapshot-minutes`: each snapshot is a model folder of its own that loads, taken
// during training (fewer or as many steps as the final model), and bad lists are refused with a
// one-line error naming the option.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "adf/field/model.h"
#include "adf_process.h"

namespace adf::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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

}  // namespace
}  // namespace adf::test
