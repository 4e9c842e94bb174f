// `adf batch` end to end on two tiny synth scenes: sharding splits the list, a re-run skips
// complete scenes, a scene with a half-written stage resumes, a failing scene is reported while
// the other completes; --holdout-pairs and --no-validate reach every scene, and the validation
// figures reach DONE and the summary.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "adf/core/folder_lock.h"
#include "adf_process.h"

namespace adf::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Tiny runs: 30 steps of 8192 samples and a 32^3 extraction at density 1 without colours (a field this young
// has little above the default threshold 10) keep a scene at a few seconds.
class BatchCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("batch_cli"));
    for (const auto& [name, seed] : {std::pair{"alpha", "1"}, std::pair{"beta", "2"}}) {
      const AdfResult r = run_adf({"synth", (*dir_ / name).string(), "--views", "8", "--width", "64", "--height", "48",
                                   "--samples", "1", "--seed", seed},
                                  *dir_ / (std::string(name) + "-synth.log"));
      ASSERT_EQ(r.exit_code, 0) << r.output;
    }
  }
  static void TearDownTestSuite() { delete dir_; }

  static AdfResult batch(const fs::path& list, const fs::path& root, std::vector<std::string> extra,
                         const std::string& log_name) {
    std::vector<std::string> args = {"batch", list.string(), "--out", root.string(), "--steps", "30", "--pairs", "2",
                                     "--holdout", "4", "--batch-samples", "8192", "--mesh-resolution", "32",
                                     "--mesh-threshold", "1", "--mesh-no-color"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_adf(args, *dir_ / log_name);
  }
  static json read_json(const fs::path& path) { return json::parse(file_text(path)); }

  static fs::path* dir_;
};
fs::path* BatchCli::dir_ = nullptr;

TEST_F(BatchCli, ShardsSplitTheListAndReRunsSkipOrResume) {
  const fs::path list = *dir_ / "scenes.txt";
  std::ofstream(list) << "# two tiny scenes\nalpha\n\nbeta\n";
  const fs::path root = *dir_ / "root";

  // --holdout-pairs 8: the 8 views hold one pair (3, 4), validated into alpha/validation.
  AdfResult r = batch(list, root, {"--shard", "0/2", "--holdout-pairs", "8"}, "shard0.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(root / "alpha" / "DONE"));
  EXPECT_TRUE(fs::exists(root / "alpha" / "validation" / "validation.json"));
  EXPECT_FALSE(fs::exists(root / "beta"));  // list index 1 belongs to shard 1
  json summary = read_json(root / "summary-shard-0-of-2.json");
  ASSERT_EQ(summary["scenes"].size(), 1u);
  EXPECT_EQ(summary["scenes"][0]["name"], "alpha");
  EXPECT_EQ(summary["scenes"][0]["status"], "done");
  EXPECT_EQ(summary["scenes"][0]["pairs"], 2);
  EXPECT_FALSE(summary["scenes"][0]["test_psnr"].is_null());  // --holdout 4 keeps views 0 and 4 out
  const json& validation = summary["scenes"][0]["validation"];
  ASSERT_TRUE(validation.is_object()) << summary.dump(2);
  EXPECT_EQ(validation["pairs"], 1);
  for (const char* key : {"warp_error", "warp_error_classical", "warp_error_ratio", "label_vs_classical_median_px",
                          "psnr", "valid_fraction"})
    EXPECT_TRUE(validation.contains(key)) << key;
  EXPECT_EQ(read_json(root / "alpha" / "DONE")["validation"], validation);
  EXPECT_NE(r.output.find("alpha"), std::string::npos);
  EXPECT_FALSE(fs::exists(root / "summary.json"));  // shards never write the unsharded file

  r = batch(list, root, {"--shard", "1/2", "--no-validate"}, "shard1.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(root / "beta" / "DONE"));
  EXPECT_TRUE(read_json(root / "beta" / "DONE")["validation"].is_null());
  EXPECT_FALSE(fs::exists(root / "beta" / "validation"));
  // adf validate on its own: alpha's model validates; beta's holds no pairs, a one-line error.
  r = run_adf({"validate", (root / "alpha" / "model").string(), "--out", (*dir_ / "alpha-validation").string()},
              *dir_ / "validate-alpha.log");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(*dir_ / "alpha-validation" / "validation.json"));
  EXPECT_NE(r.output.find("overall (pixel-weighted)"), std::string::npos) << r.output;
  r = run_adf({"validate", (root / "beta" / "model").string()}, *dir_ / "validate-beta.log");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("adf: error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("holdout_pairs"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(root / "beta" / "dataset" / "manifest.json"));
  EXPECT_TRUE(fs::exists(root / "beta" / "log.txt"));
  {
    // A second writer of a dataset (here: this test holds its lock) is refused, naming the first.
    const FolderLock holder(root / "beta" / "dataset", "adf test");
    r = run_adf({"bake", (root / "beta" / "model").string(), "--out", (root / "beta" / "dataset").string(), "--pairs", "1"},
                *dir_ / "bake-locked.log");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("in use by adf test (pid " + std::to_string(::getpid())), std::string::npos) << r.output;
  }

  const auto done_time = fs::last_write_time(root / "alpha" / "DONE");
  r = batch(list, root, {"--shard", "0/2", "--holdout-pairs", "8"}, "shard0-again.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_json(root / "summary-shard-0-of-2.json")["scenes"][0]["status"], "skipped");
  EXPECT_EQ(fs::last_write_time(root / "alpha" / "DONE"), done_time);

  // As if killed between writing the mesh and the occupancy grid: the model is kept, the
  // extraction and the bake's summary are redone.
  fs::remove(root / "alpha" / "DONE");
  fs::remove(root / "alpha" / "model" / "occupancy.bin");
  r = batch(list, root, {"--shard", "0/2", "--holdout-pairs", "8"}, "shard0-resume.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_json(root / "summary-shard-0-of-2.json")["scenes"][0]["status"], "done");
  const std::string log = file_text(root / "alpha" / "log.txt");
  EXPECT_NE(log.find("train: " + (root / "alpha" / "model" / "model.adf").string() + " exists, skipped"),
            std::string::npos) << log;
  EXPECT_NE(log.find("[2/4] extract the mesh"), std::string::npos) << log;
  EXPECT_NE(log.find("validate: " + (root / "alpha" / "validation" / "validation.json").string() + " exists, skipped"),
            std::string::npos) << log;
  EXPECT_TRUE(fs::exists(root / "alpha" / "model" / "occupancy.bin"));
}

TEST_F(BatchCli, AFailingSceneIsReportedWhileTheOtherCompletes) {
  const fs::path list = *dir_ / "with-missing.txt";
  std::ofstream(list) << "no_such_capture\nbeta\n";
  const fs::path root = *dir_ / "root-missing";
  const AdfResult r = batch(list, root, {"--jobs", "2"}, "missing.log");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("1 of 2 scenes failed"), std::string::npos) << r.output;
  const json summary = read_json(root / "summary.json");
  ASSERT_EQ(summary["scenes"].size(), 2u);
  EXPECT_EQ(summary["scenes"][0]["status"], "failed");
  EXPECT_NE(summary["scenes"][0]["error"].get<std::string>().find("no such file or folder"), std::string::npos)
      << summary.dump(2);
  EXPECT_EQ(summary["scenes"][1]["status"], "done");
  EXPECT_TRUE(fs::exists(root / "beta" / "DONE"));
  EXPECT_FALSE(fs::exists(root / "no_such_capture" / "DONE"));
}

}  // namespace
}  // namespace adf::test
