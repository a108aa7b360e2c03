#include "core/allocator.h"

#include <malloc.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>

namespace rmx::core {

void KeepFreedMemoryForReuse(size_t keep_bytes) {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);                         // no per-block mmap: large blocks come from the heap
  mallopt(M_TRIM_THRESHOLD, int(keep_bytes));     // return free heap above this much to the system
  mallopt(M_TOP_PAD, 64 << 20);                   // grow the heap in 64 MiB steps, not one page at a time
  // One arena for every thread: a thread's own arena cannot hold a block above 64 MiB, and glibc then
  // maps it afresh whatever M_MMAP_MAX says (a 128 MB payload assembled on the chunk fetcher's thread).
  mallopt(M_ARENA_MAX, 1);
#else
  (void)keep_bytes;
#endif
}

std::optional<std::string> HugePageTunables(const char* rmx_setting, const char* glibc_tunables,
                                            const std::string& thp_modes) {
  if (rmx_setting && std::strcmp(rmx_setting, "0") == 0) return std::nullopt;
  const std::string current = glibc_tunables ? glibc_tunables : "";
  if (current.find("glibc.malloc.hugetlb") != std::string::npos) return std::nullopt;  // set (by us or the user)
  if (thp_modes.find("[always]") == std::string::npos && thp_modes.find("[madvise]") == std::string::npos)
    return std::nullopt;
  return (current.empty() ? "" : current + ":") + "glibc.malloc.hugetlb=1";
}

void UseHugePagesForMalloc(char** argv) {
#if defined(__GLIBC__) && defined(__linux__)
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string current = tunables ? tunables : "";
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(thp, modes);
  const auto value = HugePageTunables(std::getenv("RMX_MALLOC_HUGEPAGES"), tunables, modes);
  if (!value) return;
  // The resolved path, not /proc/self/exe itself: the process would be named "exe" (ps, pgrep).
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0 || size_t(n) >= sizeof self - 1) return;
  self[n] = '\0';
  if (setenv("GLIBC_TUNABLES", value->c_str(), 1) != 0) return;
  execv(self, argv);
  // exec failed: carry on without huge pages, and leave the environment as it was.
  if (tunables) setenv("GLIBC_TUNABLES", current.c_str(), 1);
  else unsetenv("GLIBC_TUNABLES");
#else
  (void)argv;
#endif
}

}  // namespace rmx::core
