#include "adf/bake/pair_pipeline.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "adf/core/parallel.h"

namespace adf::bake {
namespace {

// Bakes of uneven length (later pairs finish first when run at once) still reach finish in
// pair order, skipped pairs included, and each exactly once.
TEST(PairPipeline, FinishesInPairOrderWithSkippedPairs) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 4);
  const int n = 12;
  std::vector<int> prepared, finished;
  std::vector<std::optional<int>> results;
  std::atomic<int> concurrent{0}, max_concurrent{0};
  run_pair_pipeline(
      n, 3,
      [&](int k) -> std::optional<int> {
        prepared.push_back(k);
        if (k % 4 == 1) return std::nullopt;  // "already complete"
        return k * 10;
      },
      [&](int& job) {
        const int now = ++concurrent;
        for (int m = max_concurrent; now > m && !max_concurrent.compare_exchange_weak(m, now);) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(job % 30 == 0 ? 30 : 2));
        --concurrent;
        return job + 1;
      },
      [&](int k, std::optional<int> result) {
        finished.push_back(k);
        results.push_back(result);
      });
  std::vector<int> order(n);
  for (int k = 0; k < n; ++k) order[k] = k;
  EXPECT_EQ(prepared, order);
  EXPECT_EQ(finished, order);
  for (int k = 0; k < n; ++k) {
    if (k % 4 == 1) EXPECT_FALSE(results[k].has_value()) << k;
    else EXPECT_EQ(results[k], k * 10 + 1) << k;
  }
  EXPECT_LE(max_concurrent.load(), 3);  // at most in_flight pairs between prepare and finish
}

TEST(PairPipeline, OnePairInFlightBakesOneAtATime) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 4);
  std::atomic<int> concurrent{0};
  int max_seen = 0, finished = 0;
  run_pair_pipeline(
      6, 1, [](int k) -> std::optional<int> { return k; },
      [&](int& job) {
        max_seen = std::max(max_seen, ++concurrent);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        --concurrent;
        return job;
      },
      [&](int, std::optional<int>) { ++finished; });
  EXPECT_EQ(max_seen, 1);
  EXPECT_EQ(finished, 6);
}

// A throwing bake stops the pipeline with its exception; no later pair is finished, and a
// finish already running completes all of its parallel work (it is not cancelled half-way).
TEST(PairPipeline, ABakeErrorStopsThePipelineAndFinishesAreNotCutShort) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 4);
  std::vector<int> finished;
  std::atomic<bool> cut_short{false};
  const auto run = [&] {
    run_pair_pipeline(
        8, 3, [](int k) -> std::optional<int> { return k; },
        [](int& job) {
          if (job == 3) throw std::runtime_error("pair 3 failed");
          return job;
        },
        [&](int k, std::optional<int>) {
          std::atomic<int> items{0};
          parallel_for(0, 64, 1, [&](std::int64_t) {
            std::this_thread::sleep_for(std::chrono::microseconds(300));
            ++items;
          });
          if (items != 64) cut_short = true;
          finished.push_back(k);
        });
  };
  EXPECT_THROW(
      {
        try {
          run();
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "pair 3 failed");
          throw;
        }
      },
      std::runtime_error);
  for (int k : finished) EXPECT_LT(k, 3);
  EXPECT_FALSE(cut_short);
}

// Every job and result is destroyed when a bake throws, those still in the pipeline's buffers
// too (LeakSanitizer found them leaked while the pipeline's items owned them).
TEST(PairPipeline, ABakeErrorLeavesNoJobOrResultAlive) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 4);
  static std::atomic<int> alive{0};
  struct Counted {
    int k = 0;
    explicit Counted(int value) : k(value) { ++alive; }
    Counted(const Counted& other) : k(other.k) { ++alive; }
    Counted& operator=(const Counted&) = default;
    ~Counted() { --alive; }
  };
  EXPECT_THROW(run_pair_pipeline(
                   16, 4, [](int k) -> std::optional<Counted> { return Counted(k); },
                   [](Counted& job) {
                     if (job.k == 5) throw std::runtime_error("pair 5 failed");
                     return Counted(job.k);
                   },
                   // Slow finishes: baked pairs wait in the pipeline's buffer for their turn.
                   [](int, std::optional<Counted>) { std::this_thread::sleep_for(std::chrono::milliseconds(10)); }),
               std::runtime_error);
  EXPECT_EQ(alive.load(), 0);
}

TEST(PairPipeline, NoPairsCallsNothing) {
  int calls = 0;
  run_pair_pipeline(
      0, 2, [&](int) -> std::optional<int> { return ++calls; }, [&](int& j) { return j + ++calls; },
      [&](int, std::optional<int>) { ++calls; });
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace adf::bake
