#pragma once
// Heap settings for processes that render in bulk (adf, the benches). Call both at the start of
// main, huge pages first; each is a no-op outside glibc on Linux.
namespace adf {

// Per-view buffers (rays, per-ray outputs, images: 1-30 MB each, allocated and freed for every
// render of a bake) are reused from the heap instead of fresh mmap pages, which the kernel faults
// in and zeroes each time (perf of adf bake at 640x480: ~3% of the CPU time, and more of the
// wall time of the single-threaded stages).
void keep_large_buffers_on_the_heap();

// Re-executes the program once (execv of /proc/self/exe, same argv) with glibc's malloc told to
// back its heaps with transparent huge pages (GLIBC_TUNABLES=glibc.malloc.hugetlb=1, glibc >=
// 2.35), so that the hundreds of megabytes a bake touches (model, meshes, occupancy grids) fault
// in 2 MB at a time instead of 4 KB: with 4 KB pages, page faults are most of adf bake's
// start-up on the project's VM (~20 us a fault; measured on a 1-pair bake at 640x480: 4.65 s
// without this and the mallopt settings above, 3.53 s with them, docs/benchmarks.md). Nothing happens
// when the variable ADF_HUGE_PAGE_HEAP is set (to 0 by a user who opts out, to 1 by the
// re-executed process), when GLIBC_TUNABLES already sets glibc.malloc.hugetlb, when transparent
// huge pages are off ("[never]" in /sys/kernel/mm/transparent_hugepage/enabled), under valgrind
// (its preload in LD_PRELOAD), or when execv fails (the program then goes on as it is).
void use_huge_page_heap(char** argv);

}  // namespace adf
