#include "core/chunking.h"

#include <array>

#include "core/checksum.h"

namespace rmx::core {
namespace {

// 256 fixed pseudo-random words (splitmix64 from a fixed seed): part of the wire format, since both
// sides must cut at the same places. Never change it without a new chunk-format version.
std::array<uint64_t, 256> GearTable() {
  std::array<uint64_t, 256> t{};
  uint64_t x = 0x726d782d67656172ULL;  // "rmx-gear"
  for (auto& v : t) {
    x += 0x9e3779b97f4a7c15ULL;
    uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    v = z ^ (z >> 31);
  }
  return t;
}

}  // namespace

std::vector<ChunkRef> SplitContent(const Bytes& data, const ChunkParams& p) {
  static const std::array<uint64_t, 256> kGear = GearTable();
  const uint64_t mask = (uint64_t(1) << p.avg_bits) - 1;
  std::vector<ChunkRef> out;
  size_t start = 0;
  while (start < data.size()) {
    const size_t limit = std::min(data.size(), start + p.max_bytes);
    size_t end = std::min(data.size(), start + p.min_bytes);
    uint64_t h = 0;
    for (; end < limit; end++) {
      h = (h << 1) + kGear[data[end]];
      if ((h & mask) == 0) {
        end++;
        break;
      }
    }
    out.push_back({Sha256Hex(data.data() + start, end - start), start, end - start});
    start = end;
  }
  return out;
}

}  // namespace rmx::core
