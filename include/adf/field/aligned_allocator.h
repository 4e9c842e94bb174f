#pragma once
// Allocator for the field's float buffers: 64-byte aligned so SIMD rows never straddle cache
// lines, and, for buffers of 2 MB and more, 2 MB aligned and marked for transparent huge pages
// (Linux madvise). The hash tables, gradient buffers and Adam moments are tens of megabytes of
// random access; with 4 KB pages nearly every fine-level lookup is also a TLB miss.
#include <cstddef>

namespace adf::field {

void* allocate_field_memory(std::size_t bytes);
void free_field_memory(void* p);

template <typename T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <typename U>
  AlignedAllocator(const AlignedAllocator<U>&) {}  // rebinding, as allocators must allow
  T* allocate(std::size_t n) { return static_cast<T*>(allocate_field_memory(n * sizeof(T))); }
  void deallocate(T* p, std::size_t) { free_field_memory(p); }
  template <typename U>
  bool operator==(const AlignedAllocator<U>&) const { return true; }
};

}  // namespace adf::field
