#include "adf/core/heap.h"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace adf {
namespace {

// Runs the probe (heap_probe.cpp) with exactly `env` and returns what it printed.
std::string run_probe(std::vector<std::string> env) {
  const std::string probe = std::string(ADF_BINARY_DIR) + "/tests/adf_heap_probe";
  const auto log = test::temp_dir("heap") / "probe.txt";
  std::vector<char*> cenv;
  for (std::string& e : env) cenv.push_back(e.data());
  cenv.push_back(nullptr);
  std::string arg0 = probe;
  char* argv[] = {arg0.data(), nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, probe.c_str(), &actions, nullptr, argv, cenv.data());
  posix_spawn_file_actions_destroy(&actions);
  EXPECT_EQ(rc, 0) << "cannot start " << probe;
  int status = 0;
  if (rc == 0) waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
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
