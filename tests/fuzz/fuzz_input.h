// Splits a fuzzer's bytes into typed fields, and writes fields in the same layout (for seeds), so
// one input format serves the fuzz targets, their seed generator and the corpus replay test.
// Lengths are little-endian u32; a field cut short by the end of the input is what remains.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rmx::fuzz {

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : p_(data), end_(data + size) {}
  uint64_t U64() { return Fixed(8); }
  uint32_t U32() { return uint32_t(Fixed(4)); }
  uint8_t U8() { return uint8_t(Fixed(1)); }
  std::vector<uint8_t> Bytes() {
    const size_t n = U32();
    const size_t take = n < size_t(end_ - p_) ? n : size_t(end_ - p_);
    std::vector<uint8_t> out(p_, p_ + take);
    p_ += take;
    return out;
  }
  std::string String() {
    auto b = Bytes();
    return std::string(b.begin(), b.end());
  }
  std::vector<uint8_t> Rest() {
    std::vector<uint8_t> out(p_, end_);
    p_ = end_;
    return out;
  }

 private:
  uint64_t Fixed(int n) {
    uint64_t v = 0;
    for (int i = 0; i < n && p_ < end_; i++) v |= uint64_t(*p_++) << (8 * i);
    return v;
  }
  const uint8_t* p_;
  const uint8_t* end_;
};

class Writer {
 public:
  void U64(uint64_t v) { Fixed(v, 8); }
  void U32(uint32_t v) { Fixed(v, 4); }
  void U8(uint8_t v) { Fixed(v, 1); }
  void Bytes(const std::vector<uint8_t>& b) {
    U32(uint32_t(b.size()));
    out_.insert(out_.end(), b.begin(), b.end());
  }
  void String(const std::string& s) { Bytes(std::vector<uint8_t>(s.begin(), s.end())); }
  void Rest(const std::vector<uint8_t>& b) { out_.insert(out_.end(), b.begin(), b.end()); }
  const std::vector<uint8_t>& out() const { return out_; }

 private:
  void Fixed(uint64_t v, int n) {
    for (int i = 0; i < n; i++) out_.push_back(uint8_t(v >> (8 * i)));
  }
  std::vector<uint8_t> out_;
};

}  // namespace rmx::fuzz
