// Content-defined chunking of model payloads for chunked transfer: boundaries follow the content
// (a gear rolling hash), so an edit or an insertion changes only the chunks around it and a receiver
// that holds an earlier version fetches only those. Each chunk is named by the SHA-256 of its bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/model.h"

namespace rmx::core {

struct ChunkParams {
  size_t min_bytes = 64 << 10;    // no boundary before this many bytes
  size_t avg_bits = 18;           // a boundary where the hash's low avg_bits bits are zero: ~256 KiB average
  size_t max_bytes = 1 << 20;     // a boundary at the latest here
};

struct ChunkRef {
  std::string digest;  // lowercase hex SHA-256 of the chunk's bytes
  size_t offset = 0;
  size_t size = 0;
};

// Splits `data` into consecutive chunks covering all of it (none for empty data). Deterministic:
// equal bytes and params give equal chunks on every host.
std::vector<ChunkRef> SplitContent(const Bytes& data, const ChunkParams& params = {});

}  // namespace rmx::core
