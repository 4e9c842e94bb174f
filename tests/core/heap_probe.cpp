// Helper of heap_test.cpp: applies core/heap.h as adf's main does, then prints what a test can
// check: the environment the process ended up with (after its re-execution) and whether a
// 20 MB block came from mmap (keep_large_buffers_on_the_heap keeps it on the heap).
#include <malloc.h>

#include <cstdio>
#include <cstdlib>

#include "adf/core/heap.h"

int main(int, char** argv) {
  adf::use_huge_page_heap(argv);
  adf::keep_large_buffers_on_the_heap();
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const char* marker = std::getenv("ADF_HUGE_PAGE_HEAP");
  void* block = std::malloc(20u << 20);
  const struct mallinfo2 info = mallinfo2();
  std::printf("tunables=%s\nmarker=%s\nmmapped=%d\n", tunables ? tunables : "(unset)", marker ? marker : "(unset)",
              info.hblkhd >= (20u << 20) ? 1 : 0);
  std::free(block);
  return 0;
}
