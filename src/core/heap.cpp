#include "adf/core/heap.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace adf {

void keep_large_buffers_on_the_heap() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum on 64-bit
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace adf
