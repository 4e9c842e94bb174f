#pragma once
// One parallel loop for the whole project (TBB underneath).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <cstdint>

namespace adf {

// Calls body(begin_i, end_i) on disjoint sub-ranges of [begin, end), at least `grain` long.
template <typename Body>
void parallel_for_ranges(std::int64_t begin, std::int64_t end, std::int64_t grain, const Body& body) {
  if (end <= begin) return;
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, grain > 0 ? grain : 1),
                    [&](const tbb::blocked_range<std::int64_t>& r) { body(r.begin(), r.end()); });
}

// Calls body(i) for every i in [begin, end).
template <typename Body>
void parallel_for(std::int64_t begin, std::int64_t end, std::int64_t grain, const Body& body) {
  parallel_for_ranges(begin, end, grain, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) body(i);
  });
}

// Runs f() once (a one-element parallel_for: the calling thread runs it) in an isolated task
// context: a cancellation of the enclosing algorithm (another task threw) does not cancel the
// parallel loops inside f half-way. f's own exceptions propagate.
template <typename F>
void run_isolated(F&& f) {
  tbb::task_group_context isolated(tbb::task_group_context::isolated);
  tbb::parallel_for(tbb::blocked_range<int>(0, 1), [&](const tbb::blocked_range<int>&) { f(); }, isolated);
}

}  // namespace adf
