#include "verb_args.h"

#include "core/utf8.h"

namespace rmx::daemon {

using core::Json;

Result<Json> Args(const core::Bytes& body) {
  if (body.empty()) return Json::object();
  auto j = core::FromCbor(body);
  if (!j.ok() || !j->is_object()) return Status::InvalidArgument("command arguments are not a CBOR object");
  // Everything a verb takes may come back in a reply that rmxctl prints as JSON (labels, context ids,
  // names): text that is not UTF-8 is refused here, for every verb, with its field named.
  RMX_RETURN_IF_ERROR(core::CheckUtf8(*j, "command arguments"));
  return j;
}

std::string OptString(const Json& a, const char* key) {
  auto it = a.find(key);
  return it != a.end() && it->is_string() ? it->get<std::string>() : std::string();
}

namespace {

Status CheckLengths(const std::vector<std::string>& v, const char* field, uint64_t max) {
  for (size_t i = 0; i < v.size(); i++)
    if (v[i].size() > max)
      return Status::InvalidArgument(std::string(field) + "[" + std::to_string(i) + "] is " +
                                     std::to_string(v[i].size()) + " bytes, more than limits.csv_field_bytes (" +
                                     std::to_string(max) + ")");
  return Status::Ok();
}

}  // namespace

Result<core::Dataset> DatasetArg(const Json& a, uint64_t field_bytes) {
  core::Dataset d;
  RMX_ASSIGN_OR_RETURN(d.features, core::StringsField(a, "features"));
  RMX_ASSIGN_OR_RETURN(const Json* x, core::Field(a, "x"));
  RMX_ASSIGN_OR_RETURN(d.x, core::ReadMatrix(*x, "x", -1, long(d.features.size())));
  RMX_ASSIGN_OR_RETURN(d.labels, core::StringsField(a, "labels"));
  if (a.contains("context_ids")) {
    RMX_ASSIGN_OR_RETURN(d.context_ids, core::StringsField(a, "context_ids"));
  }
  RMX_RETURN_IF_ERROR(CheckLengths(d.features, "features", field_bytes));
  RMX_RETURN_IF_ERROR(CheckLengths(d.labels, "labels", field_bytes));
  RMX_RETURN_IF_ERROR(CheckLengths(d.context_ids, "context_ids", field_bytes));
  RMX_RETURN_IF_ERROR(d.Validate());
  return d;
}

Json ModelRow(const store::StoredModel& m) {
  Json row = {{"owner", m.wire.owner}, {"learner", m.wire.learner}, {"kind", m.wire.kind}, {"version", m.wire.version},
              {"schema", m.wire.schema}, {"bytes", m.byte_size}, {"checksum", m.wire.checksum},
              {"status", m.status}, {"own", m.own}, {"stored_at_ms", m.stored_at_ms}};
  // Listed, not hidden, so that an operator sees what was lost (a peer's copy received again mends it).
  if (m.corrupt) row["status"] = "corrupt: payload file missing or short (was " + m.status + ")";
  row["corrupt"] = m.corrupt;
  return row;
}

Json MappingJson(const core::Mapping& m) {
  Json matrix = Json::array();
  for (long i = 0; i < m.evidence.rows(); i++) {
    Json row = Json::array();
    for (long j = 0; j < m.evidence.cols(); j++) row.push_back(m.evidence(i, j));
    matrix.push_back(row);
  }
  Json scalars = Json::object();
  for (const auto& [k, v] : m.scalars) scalars[k] = v;
  Json out = {{"peer", m.peer}, {"kind", m.kind}, {"version", m.version}, {"pairs", m.pairs}, {"scalars", scalars},
              {"samples", m.samples},
              {"evidence", {{"rows", m.evidence_rows}, {"cols", m.evidence_cols}, {"matrix", matrix}}}};
  if (!m.values.empty()) {
    Json weights = Json::array();
    for (long i = 0; i < m.values.weights.rows(); i++) {
      Json row = Json::array();
      for (long j = 0; j < m.values.weights.cols(); j++) row.push_back(m.values.weights(i, j));
      weights.push_back(row);
    }
    out["values"] = {{"space", m.values.space}, {"temperature", m.values.temperature}, {"peer", m.values.peer},
                     {"own", m.values.own}, {"weights", weights}};
  }
  return out;
}

}  // namespace rmx::daemon
