// CBOR helpers for payload codecs: numeric arrays travel as binary byte strings (little-endian IEEE
// doubles), never as text. Only codec code (.cc files of learners, envelope, config, CLI) includes this.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/status.h"

namespace rmx::core {

using Json = nlohmann::json;

Bytes ToCbor(const Json& j);
// kCorrupt with the reader's reason when the bytes are not one complete CBOR item (cbor_decode.cc).
Result<Json> FromCbor(const Bytes& bytes);

Json BinaryDoubles(const double* data, size_t n);
Json BinaryVector(const Eigen::VectorXd& v);
// {"rows": r, "cols": c, "data": binary, column-major}
Json BinaryMatrix(const Eigen::MatrixXd& m);

// Decoders check types and sizes; `what` names the field in the error.
Result<std::vector<double>> ReadDoubles(const Json& j, const std::string& what);
Result<Eigen::VectorXd> ReadVector(const Json& j, const std::string& what, long expected_size = -1);
Result<Eigen::MatrixXd> ReadMatrix(const Json& j, const std::string& what, long rows = -1, long cols = -1);

// Typed field access on a CBOR object, with the field named in the error.
Result<const Json*> Field(const Json& obj, const std::string& key);
Result<std::string> StringField(const Json& obj, const std::string& key);
Result<double> NumberField(const Json& obj, const std::string& key);
Result<int64_t> IntField(const Json& obj, const std::string& key);
Result<std::vector<std::string>> StringsField(const Json& obj, const std::string& key);

}  // namespace rmx::core
