#include "adf/core/heap.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "support/child_process.h"
#include "support/test_support.h"

namespace adf {
namespace {

// Runs the probe (heap_probe.cpp) with exactly `env` and returns what it printed.
std::string run_probe(std::vector<std::string> env) {
  const std::string probe = std::string(ADF_BINARY_DIR) + "/tests/adf_heap_probe";
  const test::ProcessResult r = test::run_process({probe}, std::move(env), test::temp_dir("heap") / "probe.txt");
  EXPECT_EQ(r.exit_code, 0) << "cannot run " << probe << ": " << r.output;
  return r.output;
}

bool huge_pages_possible() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  return std::getline(in, line) && line.find("[never]") == std::string::npos;
}

TEST(Heap, LargeBlocksStayOnTheHeap) {
  // Without the mallopt settings glibc serves a 20 MB block from a fresh mmap.
  EXPECT_NE(run_probe({"ADF_HUGE_PAGE_HEAP=0"}).find("mmapped=0"), std::string::npos);
}

TEST(Heap, ReExecutesOnceWithTheHugePageTunable) {
  if (!huge_pages_possible()) GTEST_SKIP() << "transparent huge pages are off on this machine: nothing to test";
  const std::string out = run_probe({});
  EXPECT_NE(out.find("tunables=glibc.malloc.hugetlb=1\n"), std::string::npos) << out;
  EXPECT_NE(out.find("marker=1\n"), std::string::npos) << out;
  // The user's own tunables are kept, ours appended.
  const std::string kept = run_probe({"GLIBC_TUNABLES=glibc.malloc.check=0"});
  EXPECT_NE(kept.find("tunables=glibc.malloc.check=0:glibc.malloc.hugetlb=1\n"), std::string::npos) << kept;
}

TEST(Heap, OptOutAndAnExplicitChoiceAreLeftAlone) {
  EXPECT_NE(run_probe({"ADF_HUGE_PAGE_HEAP=0"}).find("tunables=(unset)\nmarker=0\n"), std::string::npos);
  const std::string chosen = run_probe({"GLIBC_TUNABLES=glibc.malloc.hugetlb=0"});
  EXPECT_NE(chosen.find("tunables=glibc.malloc.hugetlb=0\nmarker=(unset)\n"), std::string::npos) << chosen;
}

}  // namespace
}  // namespace adf
