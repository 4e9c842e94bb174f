#pragma once
// Heap settings for processes that render in bulk (adf, the benches): per-view buffers (rays,
// per-ray outputs, images: 1-30 MB each, allocated and freed for every render of a bake) are
// reused from the heap instead of fresh mmap pages, which the kernel faults in and zeroes each
// time (perf of adf bake at 640x480: ~3% of the CPU time, and more of the wall time of the
// single-threaded stages). Call once at the start of main; a no-op outside glibc.
namespace adf {

void keep_large_buffers_on_the_heap();

}  // namespace adf
