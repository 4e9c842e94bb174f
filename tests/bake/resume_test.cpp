#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "adf/bake/dataset_writer.h"
#include "adf/core/atomic_file.h"
#include "adf/core/stop_request.h"
#include "bake_test_model.h"
#include "support/test_support.h"

namespace adf::bake {
namespace {

namespace fs = std::filesystem;

// 2 frames, 2 flows, 7 masks, 2 depths, tau, viz, the manifest entry (docs/format.md).
constexpr std::size_t kFilesPerPair = 16;

BakeOptions small_options() {
  BakeOptions o;
  o.pairs = 2;
  o.seed = 4;
  o.bake.num_foreground = 2;
  return o;
}

// Renderer: the field path (no mesh) or the hybrid one.
class BakeResume : public ::testing::TestWithParam<bool> {
 protected:
  const TriangleMesh* mesh() const { return GetParam() ? &test::tiny_bake_mesh() : nullptr; }
  BakeSummary bake(const fs::path& dir) const {
    return bake_dataset(test::tiny_bake_model(), "tiny-model", dir, small_options(), {}, mesh());
  }
};

TEST_P(BakeResume, SameSeedGivesByteIdenticalDatasets) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const auto a = test::temp_dir("bake_a"), b = test::temp_dir("bake_b");
  EXPECT_EQ(bake(a).renderer, GetParam() ? RendererChoice::Hybrid : RendererChoice::Field);
  bake(b);
  const auto fa = test::read_tree(a), fb = test::read_tree(b);
  EXPECT_EQ(fa.size(), 2u * kFilesPerPair + 1u);  // + manifest.json
  for (const auto& [name, bytes] : fa) EXPECT_TRUE(fb.count(name) && fb.at(name) == bytes) << name;
}

TEST_P(BakeResume, StopRequestFinishesThePairInFlightAndResumesByteIdentically) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  BakeOptions options = small_options();
  options.pairs = 3;
  options.pairs_in_flight = 1;  // so that exactly one pair is complete when the signal arrives
  const auto whole = test::temp_dir("bake_whole"), stopped = test::temp_dir("bake_stopped");
  bake_dataset(test::tiny_bake_model(), "tiny-model", whole, options, {}, mesh());
  install_stop_handlers();
  const auto sigterm_after_first_pair = [](const BakeProgress& p) {
    if (p.done == 1 && !stop_requested()) std::raise(SIGTERM);
  };
  EXPECT_THROW(bake_dataset(test::tiny_bake_model(), "tiny-model", stopped, options, sigterm_after_first_pair, mesh()),
               Interrupted);
  EXPECT_EQ(stop_signal(), SIGTERM);
  clear_stop_request();
  std::signal(SIGTERM, SIG_DFL);
  std::signal(SIGINT, SIG_DFL);
  // One complete pair, no manifest.json (the dataset does not claim to be complete), nothing else.
  const auto partial = test::read_tree(stopped);
  EXPECT_EQ(partial.size(), kFilesPerPair);
  EXPECT_FALSE(partial.count("manifest.json"));
  for (const auto& [name, bytes] : partial) EXPECT_TRUE(test::read_tree(whole).at(name) == bytes) << name;
  // Resumed: identical to the uninterrupted bake.
  EXPECT_EQ(bake_dataset(test::tiny_bake_model(), "tiny-model", stopped, options, {}, mesh()).skipped, 1);
  const auto fw = test::read_tree(whole), fs_ = test::read_tree(stopped);
  EXPECT_EQ(fw.size(), fs_.size());
  for (const auto& [name, bytes] : fw) EXPECT_TRUE(fs_.count(name) && fs_.at(name) == bytes) << name;
}

TEST_P(BakeResume, DeletedPairIsRegeneratedByteIdentically) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const auto dir = test::temp_dir("bake_resume");
  bake(dir);
  const auto before = test::read_tree(dir);
  // An interrupted pair: some of its files exist, its entry does not; another lost a file.
  fs::remove(dir / "manifest" / "000001.json");
  fs::remove(dir / "flow" / "000001.flo");
  fs::remove(dir / "masks" / "000000_M_ssim.exr");
  fs::remove(dir / "manifest.json");
  const BakeSummary s = bake(dir);
  EXPECT_EQ(s.baked, 2);
  EXPECT_EQ(s.skipped, 0);
  const auto after = test::read_tree(dir);
  for (const auto& [name, bytes] : before) EXPECT_TRUE(after.count(name) && after.at(name) == bytes) << name;
  // A complete dataset is skipped entirely.
  const BakeSummary again = bake(dir);
  EXPECT_EQ(again.skipped, 2);
  EXPECT_TRUE(test::read_tree(dir) == before);
}

// A pair whose entry lists another format version's files (format 2: one masks/<id>.exr) is
// baked again in this version's layout, not taken as complete.
TEST_P(BakeResume, PairOfAnOlderFormatIsBakedAgain) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const auto dir = test::temp_dir("bake_older_format");
  bake(dir);
  const auto before = test::read_tree(dir);
  nlohmann::json entry = nlohmann::json::parse(read_text_file(dir / "manifest" / "000001.json"));
  entry["files"]["masks"] = "masks/000001_AO.exr";  // a listed file that exists, in another layout
  write_text_atomically(dir / "manifest" / "000001.json", entry.dump(2) + "\n");
  const BakeSummary s = bake(dir);
  EXPECT_EQ(s.baked, 1);
  EXPECT_EQ(s.skipped, 1);
  EXPECT_TRUE(test::read_tree(dir) == before);
}

// Files are written while other pairs render (pair_pipeline.h): a failed write still fails the
// run, and the pair it belongs to is not marked complete.
TEST_P(BakeResume, BackgroundWriteFailureFailsTheRunWithoutMarkingThePair) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const auto dir = test::temp_dir("bake_write_failure");
  // A non-empty directory where pair 0's visualisation goes: renaming the finished file onto it fails.
  fs::create_directories(dir / "viz" / "000000.png" / "blocker");
  EXPECT_THROW(bake(dir), std::exception);
  EXPECT_FALSE(fs::exists(dir / "manifest" / "000000.json"));
  EXPECT_FALSE(fs::exists(dir / "manifest.json"));
  // With the obstacle gone the run completes, as a fresh one would.
  fs::remove_all(dir / "viz" / "000000.png");
  const BakeSummary s = bake(dir);
  EXPECT_EQ(s.baked + s.skipped, 2);
  const auto fresh = test::temp_dir("bake_write_failure_fresh");
  bake(fresh);
  EXPECT_TRUE(test::read_tree(dir) == test::read_tree(fresh));
}

// Pairs bake concurrently (pair_pipeline.h); the dataset is the same however many are in flight.
TEST_P(BakeResume, DatasetDoesNotDependOnPairsInFlight) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  BakeOptions one = small_options(), many = small_options();
  one.pairs = many.pairs = 3;
  one.pairs_in_flight = 1;
  many.pairs_in_flight = 3;
  const auto a = test::temp_dir("bake_in_flight_1"), b = test::temp_dir("bake_in_flight_3");
  bake_dataset(test::tiny_bake_model(), "tiny-model", a, one, {}, mesh());
  bake_dataset(test::tiny_bake_model(), "tiny-model", b, many, {}, mesh());
  const auto fa = test::read_tree(a), fb = test::read_tree(b);
  EXPECT_EQ(fa.size(), 3u * kFilesPerPair + 1u);
  EXPECT_TRUE(fa == fb);
}

// Progress counts pairs whose files are written: it never goes back, and ends at the total.
TEST_P(BakeResume, ProgressCountsWrittenPairsUpToTheTotal) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const auto dir = test::temp_dir("bake_progress");
  std::vector<int> done;
  const auto record = [&](const BakeProgress& p) {
    done.push_back(p.done);
    // Every pair reported done has its manifest entry on disk.
    for (int k = 0; k < p.done; ++k) EXPECT_TRUE(fs::exists(dir / "manifest" / (pair_id(k) + ".json"))) << k;
  };
  bake_dataset(test::tiny_bake_model(), "tiny-model", dir, small_options(), record, mesh());
  ASSERT_FALSE(done.empty());
  EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
  EXPECT_EQ(done.back(), 2);
}

INSTANTIATE_TEST_SUITE_P(Renderers, BakeResume, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "Hybrid" : "Field"; });

}  // namespace
}  // namespace adf::bake
