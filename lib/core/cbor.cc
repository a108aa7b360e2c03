#include "core/cbor.h"

#include <cmath>
#include <cstring>

namespace rmx::core {

Bytes ToCbor(const Json& j) { return Json::to_cbor(j); }

namespace {

// Doubles travel little-endian; on a little-endian host that is a plain copy.
constexpr bool kLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

void EncodeDoubles(const double* data, size_t n, uint8_t* raw) {
  if (kLittleEndian) {
    if (n) std::memcpy(raw, data, n * sizeof(double));
    return;
  }
  for (size_t i = 0; i < n; i++) {
    uint64_t bits;
    std::memcpy(&bits, &data[i], sizeof bits);
    for (int k = 0; k < 8; k++) raw[i * 8 + k] = uint8_t(bits >> (8 * k));
  }
}

void DecodeDoubles(const uint8_t* raw, size_t n, double* out) {
  if (kLittleEndian) {
    if (n) std::memcpy(out, raw, n * sizeof(double));
    return;
  }
  for (size_t i = 0; i < n; i++) {
    uint64_t bits = 0;
    for (int k = 0; k < 8; k++) bits |= uint64_t(raw[i * 8 + k]) << (8 * k);
    std::memcpy(&out[i], &bits, sizeof bits);
  }
}

// The binary string of a doubles array, checked; its length is a multiple of 8.
Result<const Json::binary_t*> DoublesBinary(const Json& j, const std::string& what) {
  if (!j.is_binary()) return Status::Corrupt(what + ": expected a binary array of doubles");
  const auto& raw = j.get_binary();
  if (raw.size() % 8 != 0) return Status::Corrupt(what + ": binary length is not a multiple of 8");
  return &raw;
}

}  // namespace

Json BinaryDoubles(const double* data, size_t n) {
  Json::binary_t::container_type raw(n * sizeof(double));
  EncodeDoubles(data, n, raw.data());
  return Json::binary(std::move(raw));
}

Json BinaryVector(const Eigen::VectorXd& v) { return BinaryDoubles(v.data(), size_t(v.size())); }

Json BinaryMatrix(const Eigen::MatrixXd& m) {
  return Json{{"rows", m.rows()}, {"cols", m.cols()}, {"data", BinaryDoubles(m.data(), size_t(m.size()))}};
}

Result<std::vector<double>> ReadDoubles(const Json& j, const std::string& what) {
  RMX_ASSIGN_OR_RETURN(const Json::binary_t* raw, DoublesBinary(j, what));
  std::vector<double> out(raw->size() / 8);
  DecodeDoubles(raw->data(), out.size(), out.data());
  return out;
}

Result<Eigen::VectorXd> ReadVector(const Json& j, const std::string& what, long expected_size) {
  RMX_ASSIGN_OR_RETURN(const Json::binary_t* raw, DoublesBinary(j, what));
  const size_t n = raw->size() / 8;
  if (expected_size >= 0 && long(n) != expected_size)
    return Status::Corrupt(what + ": expected " + std::to_string(expected_size) + " values, got " +
                           std::to_string(n));
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  DecodeDoubles(raw->data(), n, v.data());
  return v;
}

Result<Eigen::MatrixXd> ReadMatrix(const Json& j, const std::string& what, long rows, long cols) {
  if (!j.is_object()) return Status::Corrupt(what + ": expected a matrix object");
  RMX_ASSIGN_OR_RETURN(int64_t r, IntField(j, "rows"));
  RMX_ASSIGN_OR_RETURN(int64_t c, IntField(j, "cols"));
  if (r < 0 || c < 0 || (rows >= 0 && r != rows) || (cols >= 0 && c != cols))
    return Status::Corrupt(what + ": unexpected shape " + std::to_string(r) + "x" + std::to_string(c));
  RMX_ASSIGN_OR_RETURN(const Json* data, Field(j, "data"));
  RMX_ASSIGN_OR_RETURN(const Json::binary_t* raw, DoublesBinary(*data, what));
  // Divide rather than multiply: a crafted rows * cols can overflow and "match" a short buffer.
  const uint64_t n = raw->size() / 8;
  if (c == 0 ? n != 0 : (uint64_t(r) > n / uint64_t(c) || uint64_t(r) * uint64_t(c) != n))
    return Status::Corrupt(what + ": data length does not match its shape");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
  DecodeDoubles(raw->data(), size_t(n), m.data());
  return m;
}

Result<const Json*> Field(const Json& obj, const std::string& key) {
  if (!obj.is_object()) return Status::Corrupt("expected an object holding '" + key + "'");
  auto it = obj.find(key);
  if (it == obj.end()) return Status::Corrupt("missing field '" + key + "'");
  return &*it;
}

Result<std::string> StringField(const Json& obj, const std::string& key) {
  RMX_ASSIGN_OR_RETURN(const Json* f, Field(obj, key));
  if (!f->is_string()) return Status::Corrupt("field '" + key + "' is not a string");
  return f->get<std::string>();
}

Result<double> NumberField(const Json& obj, const std::string& key) {
  RMX_ASSIGN_OR_RETURN(const Json* f, Field(obj, key));
  if (!f->is_number()) return Status::Corrupt("field '" + key + "' is not a number");
  return f->get<double>();
}

Result<int64_t> IntField(const Json& obj, const std::string& key) {
  RMX_ASSIGN_OR_RETURN(const Json* f, Field(obj, key));
  if (!f->is_number_integer()) return Status::Corrupt("field '" + key + "' is not an integer");
  return f->get<int64_t>();
}

Result<std::vector<std::string>> StringsField(const Json& obj, const std::string& key) {
  RMX_ASSIGN_OR_RETURN(const Json* f, Field(obj, key));
  if (!f->is_array()) return Status::Corrupt("field '" + key + "' is not an array");
  std::vector<std::string> out;
  for (const auto& e : *f) {
    if (!e.is_string()) return Status::Corrupt("field '" + key + "' holds a non-string");
    out.push_back(e.get<std::string>());
  }
  return out;
}

}  // namespace rmx::core
