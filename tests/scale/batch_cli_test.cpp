// `adf batch` end to end on two tiny synth scenes: sharding splits the list, a re-run skips
// complete scenes, a scene with a half-written stage resumes, a failing scene is reported while
// the other completes; --holdout-pairs and --no-validate reach every scene, and the validation
// figures reach DONE and the summary. On the scenes' models: a bake stopped by SIGTERM resumes,
// a second writer of a dataset is refused, and a bake onto a full disk says so.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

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
  AdfResult r = batch(list, root, {"--jobs", "2", "--th-conf", "0.25"}, "missing.log");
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
  // A bake option given to adf batch is the one the scene's dataset was baked with.
  EXPECT_FLOAT_EQ(read_json(root / "beta" / "dataset" / "manifest.json")["thresholds"]["conf"].get<float>(), 0.25f);

  {
    // SIGTERM (Slurm's preemption and time limit) during a bake: the pairs in flight are
    // finished, manifest.json is not written, the exit status is 128 + 15, and the same command
    // resumes to a complete dataset.
    const fs::path out = *dir_ / "sigterm-bake";
    std::vector<std::string> argv = {std::string(ADF_BINARY_DIR) + "/adf", "bake", (root / "beta" / "model").string(),
                                     "--out", out.string(), "--pairs", "4", "--pairs-in-flight", "1"};
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const fs::path log_path = *dir_ / "sigterm-bake.log";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    pid_t pid = -1;
    ASSERT_EQ(::posix_spawn(&pid, cargv[0], &actions, nullptr, cargv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    const auto entries = [&] {
      std::error_code ec;
      int n = 0;
      for (auto it = fs::directory_iterator(out / "manifest", ec); !ec && it != fs::directory_iterator(); ++it)
        n += it->path().extension() == ".json" ? 1 : 0;
      return n;
    };
    // The first pair: a few seconds on 2 idle cores; more than 60 were seen beside other jobs, so up to 180.
    for (int wait = 0; wait < 3600 && entries() == 0; ++wait) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_GT(entries(), 0) << file_text(log_path);
    ::kill(pid, SIGTERM);
    const auto signalled = std::chrono::steady_clock::now();
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
    const std::string log = file_text(log_path);
    ASSERT_TRUE(WIFEXITED(status)) << log;
    EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << log;
    EXPECT_LT(seconds, 60.0);  // one pair in flight: a few seconds on 2 idle cores; 60 for a loaded machine
    EXPECT_NE(log.find("adf: stopped: "), std::string::npos) << log;
    EXPECT_NE(log.find("the same command resumes"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out / "manifest.json"));
    EXPECT_LT(entries(), 4);
    r = run_adf({"bake", (root / "beta" / "model").string(), "--out", out.string(), "--pairs", "4"},
                *dir_ / "sigterm-resume.log");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(out / "manifest.json"));
    EXPECT_EQ(entries(), 4);
  }
  {
    // A second writer of a dataset (here: this test holds its lock) is refused, naming the first.
    const FolderLock holder(root / "beta" / "dataset", "adf test");
    r = run_adf({"bake", (root / "beta" / "model").string(), "--out", (root / "beta" / "dataset").string(), "--pairs", "1"},
                *dir_ / "bake-locked.log");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("in use by adf test (pid " + std::to_string(::getpid())), std::string::npos) << r.output;
  }
}

// Every option of adf run reaches each scene's child adf run (one definition parses and forwards
// them, tools/adf/option_schema.h): non-default values from each group (training, pose, stop
// rule, bake, render, masks) appear in the child's command line in log.txt, and the child parses
// them (its error is the missing scene's, not a bad option).
TEST_F(BatchCli, EveryRunOptionIsForwardedToTheScenes) {
  const fs::path list = *dir_ / "forward.txt";
  std::ofstream(list) << "no_such_capture\n";
  const fs::path root = *dir_ / "root-forward";
  const std::vector<std::string> given = {"--no-validate", "--matcher", "sequential", "--no-quadratic-overlap",
                                          "--min-inliers", "15", "--stop-min-gain", "0.25", "--textures", "renders",
                                          "--renderer", "field", "--fp32-mlp", "--th-conf", "0.25", "--th-mb", "5",
                                          "--pairs-in-flight", "2", "--foreground", "1", "--stereo",
                                          "--baseline", "0.01r:0.05r"};
  const AdfResult r = batch(list, root, given, "forward.log");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const std::string log = file_text(root / "no_such_capture" / "log.txt");
  for (std::size_t k = 0; k < given.size(); ++k) {
    const bool valued = k + 1 < given.size() && given[k + 1].rfind("--", 0) != 0;
    const std::string expected = " " + given[k] + (valued ? " " + given[k + 1] : "");
    EXPECT_NE(log.find(expected), std::string::npos) << expected << " missing from\n" << log;
    if (valued) ++k;
  }
  EXPECT_NE(log.find("no such file or folder"), std::string::npos) << log;
}

// A full disk (a 384 KiB tmpfs; a pair at 64x48 takes 130-250 KiB, so one or two fit of four): the bake exits with status 1
// and one error line naming the file it could not write and the system's cause, and every pair
// whose manifest entry exists lists only files that exist and are whole (a write that fails never
// takes its final name). Needs a tmpfs mount: root or CAP_SYS_ADMIN, else it skips.
TEST_F(BatchCli, ABakeOnAFullDiskSaysSoAndClaimsNoIncompletePair) {
  const fs::path mount_point = *dir_ / "full-disk";
  fs::create_directories(mount_point);
  if (::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=384k") != 0)
    GTEST_SKIP() << "cannot mount a 384 KiB tmpfs at " << mount_point << " (" << std::strerror(errno)
                 << "): needs root or CAP_SYS_ADMIN";
  struct Unmount {
    fs::path at;
    ~Unmount() { ::umount2(at.c_str(), MNT_DETACH); }
  } unmount{mount_point};

  const fs::path model = *dir_ / "full-disk-model";
  AdfResult r = run_adf({"train", (*dir_ / "alpha").string(), "--out", model.string(), "--steps", "30",
                         "--batch-samples", "8192"},
                        *dir_ / "full-disk-train.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path out = mount_point / "dataset";
  r = run_adf({"bake", model.string(), "--out", out.string(), "--pairs", "4", "--renderer", "field"},
              *dir_ / "full-disk-bake.log");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::string error_line;
  for (size_t at = r.output.find("adf: error: "); at != std::string::npos; at = r.output.find("adf: error: ", at + 1)) {
    EXPECT_TRUE(error_line.empty()) << "more than one error line:\n" << r.output;
    error_line = r.output.substr(at, r.output.find('\n', at) - at);
  }
  EXPECT_NE(error_line.find("No space left on device"), std::string::npos) << r.output;
  EXPECT_NE(error_line.find(out.string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "manifest.json"));

  int complete = 0;
  for (const auto& entry : fs::directory_iterator(out / "manifest")) {
    if (entry.path().extension() != ".json") continue;
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
    const json pair = read_json(entry.path());
    std::vector<std::string> files;
    for (const auto& [key, value] : pair["files"].items()) {
      if (value.is_string()) files.push_back(value.get<std::string>());
      if (value.is_object())
        for (const auto& [mask, path] : value.items()) files.push_back(path.get<std::string>());
    }
    EXPECT_FALSE(files.empty()) << entry.path();
    for (const std::string& f : files) {
      EXPECT_TRUE(fs::exists(out / f)) << f;
      EXPECT_GT(fs::exists(out / f) ? fs::file_size(out / f) : 0u, 0u) << f;
    }
    ++complete;
  }
  EXPECT_GE(complete, 1);  // else the check above held for no pair
  EXPECT_LT(complete, 4);
  // What the disk holds is resumable once there is room: the same command on a copy completes.
  const fs::path copy = *dir_ / "full-disk-copy";
  fs::copy(out, copy, fs::copy_options::recursive);
  r = run_adf({"bake", model.string(), "--out", copy.string(), "--pairs", "4", "--renderer", "field"},
              *dir_ / "full-disk-resume.log");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(copy / "manifest.json"));
}

}  // namespace
}  // namespace adf::test
