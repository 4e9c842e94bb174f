#include "adf/core/heap.h"

// A C library header first: it defines __GLIBC__, which the #if tests below read (without one
// they are false and both functions compile to nothing, which tests/core/heap_test.cpp catches).
#include <cstdlib>

#if defined(__GLIBC__) && defined(__linux__)
#include <gnu/libc-version.h>
#include <malloc.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#endif

namespace adf {

void keep_large_buffers_on_the_heap() {
#if defined(__GLIBC__) && defined(__linux__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum on 64-bit
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

#if defined(__GLIBC__) && defined(__linux__)
namespace {

constexpr const char* kMarker = "ADF_HUGE_PAGE_HEAP";
constexpr const char* kTunable = "glibc.malloc.hugetlb";

bool glibc_has_hugetlb_tunable() {
  int major = 0, minor = 0;
  return std::sscanf(gnu_get_libc_version(), "%d.%d", &major, &minor) == 2 && (major > 2 || (major == 2 && minor >= 35));
}

bool transparent_huge_pages_enabled() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  return std::getline(in, line) && line.find("[never]") == std::string::npos;
}

}  // namespace
#endif

void use_huge_page_heap(char** argv) {
#if defined(__GLIBC__) && defined(__linux__)
  if (argv == nullptr || argv[0] == nullptr || std::getenv(kMarker) != nullptr) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string before = tunables ? tunables : "";
  if (before.find(kTunable) != std::string::npos) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload != nullptr && std::string(preload).find("vgpreload") != std::string::npos) return;
  if (!glibc_has_hugetlb_tunable() || !transparent_huge_pages_enabled()) return;
  const std::string value = (before.empty() ? "" : before + ":") + kTunable + "=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0 || setenv(kMarker, "1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not replaced: carry on with the default heap and the caller's environment.
  if (tunables) setenv("GLIBC_TUNABLES", before.c_str(), 1);
  else unsetenv("GLIBC_TUNABLES");
  unsetenv(kMarker);
#else
  (void)argv;
#endif
}

}  // namespace adf
