#pragma once
// Pairs baked several at a time, handed on in pair order (adf bake, adf_bake_bench).
//
// For k = 0 .. n-1: prepare(k) (one call at a time, in pair order) returns the pair's job, or
// nullopt when there is nothing to bake (a pair already complete); bake(job) runs concurrently;
// finish(k, result) (one call at a time, in pair order) gets the baked result, or nullopt for a
// skipped pair. At most `in_flight` (>= 1) pairs are between prepare and the end of finish.
// One pair's single-threaded stages (masks, foreground, the tails of its parallel loops) and its
// finish (writing files) then overlap other pairs' rendering; alone, a pair's render keeps 1.92
// of two cores busy, its masks 1.34, its foreground and outputs 1.08 (docs/benchmarks.md).
//
// A stop request (core/stop_request.h) starts no further pair; the pairs in flight are baked and
// finished, then run_pair_pipeline returns (the caller tells by stop_requested()).
//
// Each bake and each finish runs in an isolated TBB context: when one stage throws, the
// pipeline stops and rethrows that exception, but the parallel loops of a bake or a finish
// already running are not cancelled half-way (a finish writes all of a pair's files, or throws;
// a cancelled loop would return early without an error).
#include <tbb/parallel_pipeline.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "adf/core/parallel.h"
#include "adf/core/stop_request.h"

namespace adf::bake {

template <typename Prepare, typename Bake, typename Finish>
void run_pair_pipeline(int n, int in_flight, Prepare&& prepare, Bake&& bake, Finish&& finish) {
  using Job = typename std::invoke_result_t<Prepare&, int>::value_type;
  using Result = std::invoke_result_t<Bake&, Job&>;
  struct Token {
    int index = 0;
    std::optional<Job> job;
    std::optional<Result> result;
  };
  if (n <= 0) return;
  // The tokens are owned here, one slot a pair (null outside prepare .. finish), and the
  // pipeline passes raw pointers: a pipeline cancelled by an exception drops the items in its
  // buffers without destroying them, so owning items (a shared_ptr each) leaked their pairs.
  std::vector<std::unique_ptr<Token>> owned(static_cast<std::size_t>(n));
  int next = 0;
  const auto input = [&](tbb::flow_control& control) -> Token* {
    if (next >= n || stop_requested()) {
      control.stop();
      return nullptr;
    }
    std::unique_ptr<Token>& token = owned[static_cast<std::size_t>(next)];
    token = std::make_unique<Token>();
    token->index = next++;
    token->job = prepare(token->index);
    return token.get();
  };
  const auto work = [&](Token* token) -> Token* {
    if (token->job) run_isolated([&] { token->result.emplace(bake(*token->job)); });
    token->job.reset();
    return token;
  };
  const auto output = [&](Token* token) {
    run_isolated([&] { finish(token->index, std::move(token->result)); });
    owned[static_cast<std::size_t>(token->index)].reset();
  };
  const auto tokens = static_cast<std::size_t>(in_flight < 1 ? 1 : in_flight);
  tbb::parallel_pipeline(tokens, tbb::make_filter<void, Token*>(tbb::filter_mode::serial_in_order, input) &
                                     tbb::make_filter<Token*, Token*>(tbb::filter_mode::parallel, work) &
                                     tbb::make_filter<Token*, void>(tbb::filter_mode::serial_in_order, output));
}

}  // namespace adf::bake
