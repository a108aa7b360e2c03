#include "core/allocator.h"

#include <malloc.h>

namespace rmx::core {

void KeepFreedMemoryForReuse(size_t keep_bytes) {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);                         // no per-block mmap: large blocks come from the heap
  mallopt(M_TRIM_THRESHOLD, int(keep_bytes));     // return free heap above this much to the system
  mallopt(M_TOP_PAD, 64 << 20);                   // grow the heap in 64 MiB steps, not one page at a time
#else
  (void)keep_bytes;
#endif
}

}  // namespace rmx::core
