// Process-wide allocator tuning for processes that move large models (rmxd, rmx-inject).
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace rmx::core {

// glibc malloc by default serves every large block (a model payload, its decoded copy) with a fresh
// mmap and returns it with munmap on free, so every byte of every received model is page-faulted in
// anew. On this project's VM a page fault costs more than copying the page: the receiver's decode and
// validation ran at ≈ 60 MB/s instead of ≈ 350 MB/s (docs/performance.md, `rmx-bench intake`). This
// serves large blocks from the heap and keeps up to `keep_bytes` of freed heap for reuse (what lies
// above it is still returned to the system). All threads share that one heap: a thread's own arena
// holds no block above 64 MiB and glibc maps such a block afresh for it regardless (run 9 of
// docs/performance.md: a 128 MB model assembled on the chunk fetcher's thread). Call once, first
// thing in main(), before any thread starts.
void KeepFreedMemoryForReuse(size_t keep_bytes = size_t(512) << 20);

// Page faults again: glibc (2.35+) can ask the kernel for transparent huge pages for the heap
// (tunable glibc.malloc.hugetlb=1: one fault per 2 MiB instead of per 4 KiB; see docs/performance.md
// run 4 for what it changed here), but reads its tunables only at process start. When the kernel
// offers THP (transparent_hugepage/enabled is "always" or "madvise"), GLIBC_TUNABLES does not set
// glibc.malloc.hugetlb already and RMX_MALLOC_HUGEPAGES is not "0", this adds it and re-executes the
// program in place: same PID, name and arguments (the file /proc/self/exe points to). Returns when it
// did not re-execute (also when exec failed). Call first thing in main(), before any thread starts.
void UseHugePagesForMalloc(char** argv);

// The decision above, without the process: the GLIBC_TUNABLES value to re-execute with, or none
// (RMX_MALLOC_HUGEPAGES is "0", the tunable is already set, or `thp_modes`, the first line of
// /sys/kernel/mm/transparent_hugepage/enabled, selects neither "always" nor "madvise"). Other
// tunables the user set are kept.
std::optional<std::string> HugePageTunables(const char* rmx_setting, const char* glibc_tunables,
                                            const std::string& thp_modes);

}  // namespace rmx::core
