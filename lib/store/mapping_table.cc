// The store's mappings table: agreed mappings per (peer, kind, version), their pairs, scalars and
// evidence as CBOR.
#include <spdlog/spdlog.h>

#include "core/cbor.h"
#include "store/statement.h"
#include "store/store.h"

namespace rmx::store {
namespace {

core::Bytes EncodeMapping(const core::Mapping& m) {
  core::Json pairs = core::Json::object(), scalars = core::Json::object();
  for (const auto& [k, v] : m.pairs) pairs[k] = v;
  for (const auto& [k, v] : m.scalars) scalars[k] = v;
  core::Json body = {{"pairs", pairs},
                     {"scalars", scalars},
                     {"evidence", core::BinaryMatrix(m.evidence)},
                     {"evidence_rows", m.evidence_rows},
                     {"evidence_cols", m.evidence_cols},
                     {"samples", m.samples}};
  if (!m.values.empty())
    body["values"] = {{"space", m.values.space}, {"temperature", m.values.temperature}, {"peer", m.values.peer},
                      {"own", m.values.own}, {"weights", core::BinaryMatrix(m.values.weights)}};
  return core::ToCbor(body);
}

// The value map of a stored mapping (optional: mappings stored before value maps have none).
Status DecodeValues(const core::Json& body, core::ValueMap* v) {
  if (!body.contains("values")) return Status::Ok();
  const core::Json& j = body["values"];
  RMX_ASSIGN_OR_RETURN(v->space, core::StringField(j, "space"));
  RMX_ASSIGN_OR_RETURN(v->temperature, core::NumberField(j, "temperature"));
  RMX_ASSIGN_OR_RETURN(v->peer, core::StringsField(j, "peer"));
  RMX_ASSIGN_OR_RETURN(v->own, core::StringsField(j, "own"));
  RMX_ASSIGN_OR_RETURN(const core::Json* w, core::Field(j, "weights"));
  RMX_ASSIGN_OR_RETURN(v->weights, core::ReadMatrix(*w, "value map weights", long(v->own.size()), long(v->peer.size()) + 1));
  if (v->space.empty() || !(v->temperature > 0) || !v->weights.allFinite())
    return Status::Corrupt("value map is inconsistent");
  return Status::Ok();
}

Result<core::Mapping> DecodeMapping(const Stmt& st) {
  core::Mapping m;
  m.peer = st.Text(0);
  m.kind = st.Text(1);
  m.version = uint64_t(st.Int(2));
  const std::string id = m.Id();
  auto fail = [&](const Status& s) { return s.Annotate("mapping " + id); };
  auto body = core::FromCbor(st.Blob(3));
  if (!body.ok()) return fail(body.status());
  // pairs: name -> string, scalars: name -> number.
  auto read_map = [&](const char* key, auto is_type, auto& out) -> Status {
    RMX_ASSIGN_OR_RETURN(const core::Json* obj, core::Field(*body, key));
    if (!obj->is_object()) return Status::Corrupt(std::string(key) + " is not an object");
    for (const auto& [k, v] : obj->items()) {
      if (!is_type(v)) return Status::Corrupt(std::string(key) + " entry '" + k + "' has the wrong type");
      out[k] = v.template get<typename std::decay_t<decltype(out)>::mapped_type>();
    }
    return Status::Ok();
  };
  Status s = read_map("pairs", [](const core::Json& v) { return v.is_string(); }, m.pairs);
  if (s.ok()) s = read_map("scalars", [](const core::Json& v) { return v.is_number(); }, m.scalars);
  if (!s.ok()) return fail(s);
  auto evidence = core::Field(*body, "evidence");
  if (!evidence.ok()) return fail(evidence.status());
  auto matrix = core::ReadMatrix(**evidence, "evidence");
  if (!matrix.ok()) return fail(matrix.status());
  m.evidence = std::move(matrix).value();
  auto rows = core::StringsField(*body, "evidence_rows");
  auto cols = core::StringsField(*body, "evidence_cols");
  auto samples = core::IntField(*body, "samples");
  if (!rows.ok()) return fail(rows.status());
  if (!cols.ok()) return fail(cols.status());
  if (!samples.ok()) return fail(samples.status());
  m.evidence_rows = std::move(rows).value();
  m.evidence_cols = std::move(cols).value();
  m.samples = uint64_t(*samples);
  if (Status v = DecodeValues(*body, &m.values); !v.ok()) return fail(v);
  return m;
}

Result<std::vector<core::Mapping>> ReadMappings(Stmt& st) {
  std::vector<core::Mapping> out;
  for (;;) {
    RMX_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return out;
    RMX_ASSIGN_OR_RETURN(core::Mapping m, DecodeMapping(st));
    out.push_back(std::move(m));
  }
}

}  // namespace

// --- mappings -------------------------------------------------------------------------------------

Status Store::PutMapping(const core::Mapping& mapping) {
  core::Bytes body;
  try {
    body = EncodeMapping(mapping);
  } catch (const std::exception& e) {
    return Status::InvalidArgument("mapping " + mapping.Id() + ": " + e.what());
  }
  core::MutexLock lock(mu_);
  sqlite3* const db = this->db();
  return InTransaction(db, [&]() -> Status {
    Stmt st(db, "INSERT INTO mappings(peer, kind, version, body) VALUES(?1, ?2, ?3, ?4)");
    Status s = st.Bind(mapping.peer, mapping.kind, mapping.version, body).Run();
    if (!s.ok() && st.ExtendedError() == SQLITE_CONSTRAINT_PRIMARYKEY)
      return Status::AlreadyExists("mapping " + mapping.Id() + " is already stored");
    return s;
  });
}

Result<core::Mapping> Store::LatestMapping(const std::string& peer, const std::string& kind) const {
  core::MutexLock lock(mu_);
  sqlite3* const db = this->db();
  Stmt st(db, "SELECT peer, kind, version, body FROM mappings WHERE peer = ?1 AND kind = ?2 "
               "ORDER BY version DESC LIMIT 1");
  RMX_ASSIGN_OR_RETURN(bool found, st.Bind(peer, kind).Step());
  if (!found) return Status::NotFound("no mapping " + peer + ":" + kind + " is stored");
  return DecodeMapping(st);
}

std::vector<core::Mapping> Store::Mappings() const {
  core::MutexLock lock(mu_);
  sqlite3* const db = this->db();
  Stmt st(db, "SELECT peer, kind, version, body FROM mappings ORDER BY peer, kind, version");
  return OrLog(ReadMappings(st), "mappings");
}

}  // namespace rmx::store
