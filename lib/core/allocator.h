// Process-wide allocator tuning for processes that move large models (rmxd, rmx-inject).
#pragma once

#include <cstddef>

namespace rmx::core {

// glibc malloc by default serves every large block (a model payload, its decoded copy) with a fresh
// mmap and returns it with munmap on free, so every byte of every received model is page-faulted in
// anew. On this project's VM a page fault costs more than copying the page: the receiver's decode and
// validation ran at ≈ 60 MB/s instead of ≈ 350 MB/s (docs/performance.md, `rmx-bench intake`). This
// serves large blocks from the heap and keeps up to `keep_bytes` of freed heap for reuse (what lies
// above it is still returned to the system). Call once, first thing in main(), before any thread starts.
void KeepFreedMemoryForReuse(size_t keep_bytes = size_t(512) << 20);

}  // namespace rmx::core
