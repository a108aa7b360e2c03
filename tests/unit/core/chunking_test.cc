#include "core/chunking.h"

#include <gtest/gtest.h>

#include <random>

#include "core/checksum.h"

namespace rmx::core {
namespace {

Bytes Random(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Bytes b(n);
  for (auto& x : b) x = uint8_t(rng());
  return b;
}

// Chunks that occur in `a` but not in `b`, in bytes.
size_t NewBytes(const std::vector<ChunkRef>& a, const std::vector<ChunkRef>& b) {
  size_t n = 0;
  for (const auto& c : a) {
    bool found = false;
    for (const auto& d : b) found = found || d.digest == c.digest;
    if (!found) n += c.size;
  }
  return n;
}

TEST(Chunking, ChunksCoverTheDataInOrderWithinTheSizeBoundsAndNameTheirBytes) {
  const Bytes data = Random(5 << 20, 1);
  const ChunkParams p;
  const auto chunks = SplitContent(data, p);
  ASSERT_GT(chunks.size(), 5u);
  size_t at = 0;
  for (size_t i = 0; i < chunks.size(); i++) {
    EXPECT_EQ(chunks[i].offset, at);
    EXPECT_LE(chunks[i].size, p.max_bytes);
    if (i + 1 < chunks.size()) {
      EXPECT_GE(chunks[i].size, p.min_bytes);
    }
    EXPECT_EQ(chunks[i].digest, Sha256Hex(data.data() + at, chunks[i].size));
    at += chunks[i].size;
  }
  EXPECT_EQ(at, data.size());
}

TEST(Chunking, EmptyAndTinyData) {
  EXPECT_TRUE(SplitContent({}).empty());
  const auto one = SplitContent(Bytes{1, 2, 3});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].size, 3u);
}

TEST(Chunking, IsDeterministic) {
  const Bytes data = Random(3 << 20, 2);
  const auto a = SplitContent(data), b = SplitContent(data);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); i++) EXPECT_EQ(a[i].digest, b[i].digest);
}

TEST(Chunking, AnEditChangesOnlyTheChunksAroundIt) {
  const Bytes data = Random(8 << 20, 3);
  const auto before = SplitContent(data);
  Bytes edited = data;
  edited[4 << 20] ^= 0xff;  // same length
  EXPECT_LE(NewBytes(SplitContent(edited), before), 2 * ChunkParams().max_bytes);
  // An insertion shifts every later byte; content-defined boundaries resynchronise after it.
  Bytes inserted = data;
  inserted.insert(inserted.begin() + (2 << 20), {9, 9, 9, 9, 9, 9, 9});
  EXPECT_LE(NewBytes(SplitContent(inserted), before), 2 * ChunkParams().max_bytes);
}

}  // namespace
}  // namespace rmx::core
