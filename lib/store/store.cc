#include "store/store.h"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <unordered_set>
#include <utility>

#include "core/cbor.h"
#include "core/checksum.h"
#include "store/blob_dir.h"
#include "store/checkpointer.h"

namespace rmx::store {
namespace {

// 'rmx1' in PRAGMA application_id marks a file as ours, so that a foreign SQLite database is refused
// instead of silently gaining our tables. user_version is the schema version for future migrations.
constexpr int32_t kApplicationId = 0x726d7831;
// 1: models, datasets, peers, mappings, meta, contexts. 2: + certainties (opening a version-1 store
// adds the table; nothing else changes). 3: + models.file_bytes (a version-1 or -2 store gains the
// column, NULL in every row it holds: their payloads stay where they are), + chunks.file_bytes likewise
// (chunks came during schema 2 without a bump: a version-2 store may lack the table, and gains it).
constexpr int kSchemaVersion = 3;
// Payloads of this size or more go to a file of their own in the blob directory (blob_dir.h) instead
// of into SQLite, where WAL and checkpoint write every byte twice and read it back once.
constexpr uint64_t kFilePayloadBytes = 32 * 1024;
constexpr int kBusyTimeoutMs = 5000;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS models(
  owner TEXT NOT NULL, learner TEXT NOT NULL, version INTEGER NOT NULL,
  kind TEXT NOT NULL, schema INTEGER NOT NULL, checksum TEXT NOT NULL,
  meta BLOB NOT NULL, payload BLOB NOT NULL,
  own INTEGER NOT NULL, status TEXT NOT NULL, stored_at_ms INTEGER NOT NULL,
  file_bytes INTEGER,
  PRIMARY KEY(owner, learner, version));
CREATE TABLE IF NOT EXISTS dataset_features(name TEXT PRIMARY KEY, features TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS datasets(
  name TEXT NOT NULL REFERENCES dataset_features(name) ON DELETE CASCADE,
  row INTEGER NOT NULL, label TEXT NOT NULL, context_id TEXT, x BLOB NOT NULL,
  PRIMARY KEY(name, row));
CREATE TABLE IF NOT EXISTS peers(
  robot_id TEXT PRIMARY KEY, software TEXT NOT NULL, incarnation INTEGER NOT NULL,
  first_seen_ms INTEGER NOT NULL, last_seen_ms INTEGER NOT NULL, announce BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS mappings(
  peer TEXT NOT NULL, kind TEXT NOT NULL, version INTEGER NOT NULL, body BLOB NOT NULL,
  PRIMARY KEY(peer, kind, version));
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS contexts(
  robot TEXT NOT NULL, context_id TEXT NOT NULL, seq INTEGER NOT NULL, stamp_ms INTEGER NOT NULL,
  body BLOB NOT NULL, PRIMARY KEY(robot, context_id));
CREATE INDEX IF NOT EXISTS contexts_by_seq ON contexts(robot, seq);
CREATE TABLE IF NOT EXISTS certainties(
  robot TEXT NOT NULL, learner TEXT NOT NULL, context_id TEXT NOT NULL, seq INTEGER NOT NULL,
  stamp_ms INTEGER NOT NULL, prediction REAL NOT NULL, certainty REAL NOT NULL,
  PRIMARY KEY(robot, learner, context_id));
CREATE INDEX IF NOT EXISTS certainties_by_seq ON certainties(robot, seq);
-- stored_at_ms: when the chunk was stored or last reused by a manifest (Store::TouchChunks).
CREATE TABLE IF NOT EXISTS chunks(digest TEXT PRIMARY KEY, data BLOB NOT NULL, stored_at_ms INTEGER NOT NULL,
  file_bytes INTEGER);
)sql";
// Every table and the schema version that introduced it.
struct Table {
  const char* name;
  int since;
};
constexpr Table kTables[] = {{"models", 1},   {"dataset_features", 1}, {"datasets", 1},      {"peers", 1},
                             {"mappings", 1}, {"meta", 1},             {"contexts", 1},      {"certainties", 2},
                             {"chunks", 3}};

// file_bytes: NULL when the payload is in the row, else the length of the blob file named by the
// checksum, which holds it (the row's payload is then empty).
constexpr const char* kModelColumns =
    "owner, learner, kind, version, schema, checksum, meta, payload, own, status, stored_at_ms, file_bytes";

// SQLITE_NOTADB / SQLITE_CORRUPT mean the bytes on disk are bad, everything else is an I/O problem.
Status SqlError(sqlite3* db, const std::string& what) {
  const int code = sqlite3_errcode(db) & 0xff;
  std::string msg = what + ": " + sqlite3_errmsg(db);
  if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT) return Status::Corrupt(std::move(msg));
  return Status::Io(std::move(msg));
}

int64_t NowMs() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

// Binds a blob without the copy SQLITE_TRANSIENT makes (a whole model payload): only for bytes that
// outlive the statement's Step(), i.e. never a temporary bound in one statement and run in another.
struct BlobRef {
  const core::Bytes& bytes;
};

// A prepared statement, finalized on scope exit. Bind() takes parameters in order (?1, ?2, ...).
// uint64_t values are stored as SQLite's signed 64-bit INTEGER; versions never come near 2^63.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      status_ = SqlError(db, std::string("prepare '") + sql + "'");
      stmt_ = nullptr;
    }
  }
  ~Stmt() { sqlite3_finalize(stmt_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  template <typename... Args>
  Stmt& Bind(const Args&... args) {
    int i = 0;
    (BindOne(++i, args), ...);
    return *this;
  }

  // true: a row is ready; false: done.
  Result<bool> Step() {
    if (!status_.ok()) return status_;
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    return SqlError(db_, sqlite3_sql(stmt_));
  }
  // Runs a statement that returns no rows.
  Status Run() {
    auto r = Step();
    return r.ok() ? Status::Ok() : r.status();
  }
  // Makes the statement ready to run again with new parameters.
  Stmt& Reset() {
    if (stmt_) {
      sqlite3_reset(stmt_);
      sqlite3_clear_bindings(stmt_);
    }
    return *this;
  }
  // The single integer a query like "SELECT count(*)" returns.
  Result<int64_t> Scalar() {
    RMX_ASSIGN_OR_RETURN(bool row, Step());
    if (!row) return Status::Io(std::string(sqlite3_sql(stmt_)) + ": no result");
    return Int(0);
  }
  int ExtendedError() const { return sqlite3_extended_errcode(db_); }

  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
    return p ? std::string(p, size_t(sqlite3_column_bytes(stmt_, col))) : std::string();
  }
  core::Bytes Blob(int col) const {
    const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, col));
    return p ? core::Bytes(p, p + sqlite3_column_bytes(stmt_, col)) : core::Bytes();  // NULL for 0 bytes
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK && status_.ok()) status_ = SqlError(db_, "bind");
  }
  void BindOne(int i, const std::string& v) {
    if (stmt_) Check(sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  }
  void BindOne(int i, const char* v) { BindOne(i, std::string(v)); }
  void BindOne(int i, const std::optional<std::string>& v) {
    if (!v) Check(stmt_ ? sqlite3_bind_null(stmt_, i) : SQLITE_OK);
    else BindOne(i, *v);
  }
  void BindOne(int i, const core::Bytes& v) {
    // A null pointer would bind SQL NULL, so an empty blob is bound explicitly.
    if (stmt_) Check(v.empty() ? sqlite3_bind_zeroblob(stmt_, i, 0)
                               : sqlite3_bind_blob64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT));
  }
  // A blob SQLite reads in place (no copy): the bytes must outlive the statement's Step().
  void BindOne(int i, const BlobRef& v) {
    if (stmt_) Check(v.bytes.empty() ? sqlite3_bind_zeroblob(stmt_, i, 0)
                                     : sqlite3_bind_blob64(stmt_, i, v.bytes.data(), v.bytes.size(), SQLITE_STATIC));
  }
  void BindOne(int i, int64_t v) {
    if (stmt_) Check(sqlite3_bind_int64(stmt_, i, v));
  }
  void BindOne(int i, uint64_t v) { BindOne(i, int64_t(v)); }
  void BindOne(int i, const std::optional<int64_t>& v) {
    if (!v) Check(stmt_ ? sqlite3_bind_null(stmt_, i) : SQLITE_OK);
    else BindOne(i, *v);
  }
  void BindOne(int i, uint32_t v) { BindOne(i, int64_t(v)); }
  void BindOne(int i, bool v) { BindOne(i, int64_t(v)); }
  void BindOne(int i, double v) { Check(sqlite3_bind_double(stmt_, i, v)); }

  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;
};

Status Exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) == SQLITE_OK) return Status::Ok();
  Status s = SqlError(db, sql);
  sqlite3_free(err);
  return s;
}

// How much a COMMIT guarantees once it returns. Both survive SIGKILL of the process at any moment
// (the WAL is in the OS's page cache); they differ on a power loss or kernel crash:
//  kDurable   synchronous=FULL: the WAL is fsynced at every COMMIT, so the transaction survives too.
//             For what exists only here: own models (their versions must never be reused), datasets,
//             mappings, store metadata.
//  kCrashSafe synchronous=NORMAL: no fsync at COMMIT (only at checkpoints); after a power loss the
//             store opens consistent but may lack its last transactions. For what peers send again:
//             received models (republished on every start), chunks, memberships, certainties, peers.
//             The fsync was half of a received small model's cost (docs/performance.md).
enum class Durability { kDurable, kCrashSafe };

// Runs `body` in one write transaction. IMMEDIATE takes the write lock up front, so a concurrent
// writer (another process on the same file) waits in busy_timeout instead of failing at COMMIT.
Status InTransaction(sqlite3* db, const std::function<Status()>& body, Durability d = Durability::kDurable) {
  // A per-connection setting, no I/O; set every time so that no write inherits the last one's.
  RMX_RETURN_IF_ERROR(
      Exec(db, d == Durability::kDurable ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL"));
  RMX_RETURN_IF_ERROR(Exec(db, "BEGIN IMMEDIATE"));
  Status s = body();
  if (s.ok()) s = Exec(db, "COMMIT");
  if (!s.ok() && !sqlite3_get_autocommit(db)) (void)Exec(db, "ROLLBACK");
  return s;
}

Result<int64_t> PragmaInt(sqlite3* db, const char* sql) { return Stmt(db, sql).Scalar(); }

// Rejects files that are not SQLite, are damaged, or belong to another application. Reads only, so
// a file that is refused is left exactly as it was. Returns the file's schema version, 0 when the
// database is still empty.
Result<int64_t> CheckExisting(sqlite3* db) {
  {
    Stmt st(db, "PRAGMA quick_check");
    std::string problems;
    for (;;) {
      auto row = st.Step();
      if (!row.ok()) return SqlError(db, "integrity check");  // a file that is not SQLite fails here
      if (!*row) break;
      if (st.Text(0) != "ok") problems += (problems.empty() ? "" : "; ") + st.Text(0);
    }
    if (!problems.empty()) return Status::Corrupt("integrity check failed: " + problems);
  }
  RMX_ASSIGN_OR_RETURN(int64_t app_id, PragmaInt(db, "PRAGMA application_id"));
  RMX_ASSIGN_OR_RETURN(int64_t version, PragmaInt(db, "PRAGMA user_version"));
  RMX_ASSIGN_OR_RETURN(int64_t objects, PragmaInt(db, "SELECT count(*) FROM sqlite_master"));
  if (app_id == 0 && version == 0 && objects == 0) return 0;
  if (app_id != kApplicationId) return Status::Corrupt("not an rmx store (a SQLite database of another application)");
  if (version > kSchemaVersion)
    return Status::Unsupported("store schema " + std::to_string(version) + " is newer than this build's " +
                               std::to_string(kSchemaVersion));
  if (version < 1) return Status::Corrupt("rmx store without a schema version");
  for (const Table& table : kTables) {
    if (table.since > version) continue;
    Stmt st(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1");
    RMX_ASSIGN_OR_RETURN(bool found, st.Bind(table.name).Step());
    if (!found) return Status::Corrupt(std::string("rmx store lacks table '") + table.name + "'");
  }
  return version;
}

// Checks the file, then sets the per-connection pragmas and creates the schema in an empty file.
Status Prepare(sqlite3* db) {
  sqlite3_extended_result_codes(db, 1);
  sqlite3_busy_timeout(db, kBusyTimeoutMs);
  RMX_ASSIGN_OR_RETURN(int64_t version, CheckExisting(db));
  // A fresh file gets 16 KiB pages (SQLite's default is 4 KiB): a model's payload is a chain of
  // overflow pages, each written to the WAL and again at the checkpoint, so 4x fewer pages made a
  // received model's commit about 2x faster (docs/performance.md, run 4), while a small row still
  // commits in well under a millisecond. The size is fixed once the file has content: an existing
  // store keeps the page size it was created with (SQLite can change it only by VACUUM outside WAL).
  if (version == 0) RMX_RETURN_IF_ERROR(Exec(db, "PRAGMA page_size = 16384"));
  // WAL: a torn write is never seen after a crash. synchronous is set per transaction (Durability,
  // above); FULL here until the first one. journal_mode reports the mode it ended in; anything but
  // WAL means it was refused.
  {
    Stmt st(db, "PRAGMA journal_mode = WAL");
    RMX_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row || st.Text(0) != "wal") return Status::Io("cannot switch the store to WAL mode");
  }
  RMX_RETURN_IF_ERROR(Exec(db, "PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON"));
  if (version == kSchemaVersion) return Status::Ok();
  // A fresh file gets every table; an older store the ones added since (kSchema only creates what
  // is missing) and the columns, in one transaction with the stamp. Never in a fresh file outside
  // one: a crash in between would leave a file that is neither empty nor stamped as ours.
  return InTransaction(db, [&]() -> Status {
    RMX_RETURN_IF_ERROR(Exec(db, kSchema));
    for (const char* table : {"models", "chunks"}) {
      Stmt has(db, "SELECT count(*) FROM pragma_table_info(?1) WHERE name = 'file_bytes'");
      RMX_ASSIGN_OR_RETURN(int64_t n, has.Bind(table).Scalar());
      if (n == 0)
        RMX_RETURN_IF_ERROR(Exec(db, (std::string("ALTER TABLE ") + table + " ADD COLUMN file_bytes INTEGER").c_str()));
    }
    // Pragmas cannot take bound parameters; these are compile-time constants.
    const std::string stamp = "PRAGMA application_id = " + std::to_string(kApplicationId) +
                              "; PRAGMA user_version = " + std::to_string(kSchemaVersion);
    return Exec(db, stamp.c_str());
  });
}

// Reads a row selected with kModelColumns, and the blob file that holds its payload when there is one
// (`blobs` null: never, the payload stays empty).
Result<StoredModel> ReadModel(const Stmt& st, const BlobDir* blobs) {
  StoredModel m;
  m.wire.owner = st.Text(0);
  m.wire.learner = st.Text(1);
  m.wire.kind = st.Text(2);
  m.wire.version = uint64_t(st.Int(3));
  m.wire.schema = uint32_t(st.Int(4));
  m.wire.checksum = st.Text(5);
  m.wire.meta = st.Blob(6);
  m.wire.payload = st.Blob(7);
  m.own = st.Int(8) != 0;
  m.status = st.Text(9);
  m.stored_at_ms = st.Int(10);
  if (!st.IsNull(11) && blobs) {
    auto payload = blobs->Read(m.wire.checksum, uint64_t(st.Int(11)));
    if (!payload.ok()) {
      const std::string id = core::ModelId(m.wire.owner, m.wire.learner, m.wire.version);
      // The row is there, so a missing file is damage, not absence.
      if (payload.status().code() == Code::kNotFound) return Status::Corrupt(id + ": " + payload.status().message());
      return payload.status().Annotate(id);
    }
    m.wire.payload = std::move(payload).value();
  }
  m.byte_size = m.wire.ByteSize();
  return m;
}

// Every row; one whose blob file is missing or damaged is logged and left out, not the others.
Result<std::vector<StoredModel>> ReadModels(Stmt& st, const BlobDir& blobs) {
  std::vector<StoredModel> out;
  for (;;) {
    RMX_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return out;
    auto m = ReadModel(st, &blobs);
    if (m.ok()) out.push_back(std::move(m).value());
    else spdlog::error("store: {}", m.status().ToString());
  }
}

// Accessors without a Status in their signature report failures here, once, and return empty.
template <typename T>
T OrLog(Result<T> r, const char* what, T fallback = T()) {
  if (r.ok()) return std::move(r).value();
  spdlog::error("store: {}: {}", what, r.status().ToString());
  return fallback;
}

// Dataset rows as little-endian IEEE doubles, byte for byte, so NaN payloads survive.
core::Bytes EncodeRow(const Eigen::MatrixXd& x, long row) {
  core::Bytes out(size_t(x.cols()) * 8);
  for (long c = 0; c < x.cols(); c++) {
    uint64_t bits;
    const double v = x(row, c);
    std::memcpy(&bits, &v, sizeof bits);
    for (int k = 0; k < 8; k++) out[size_t(c) * 8 + size_t(k)] = uint8_t(bits >> (8 * k));
  }
  return out;
}

void DecodeRow(const core::Bytes& raw, Eigen::MatrixXd& x, long row) {
  for (long c = 0; c < x.cols(); c++) {
    uint64_t bits = 0;
    for (int k = 0; k < 8; k++) bits |= uint64_t(raw[size_t(c) * 8 + size_t(k)]) << (8 * k);
    std::memcpy(&x(row, c), &bits, sizeof bits);
  }
}

Result<std::string> FeaturesToText(const std::vector<std::string>& features) {
  try {
    return core::Json(features).dump();
  } catch (const std::exception& e) {  // names that are not valid UTF-8
    return Status::InvalidArgument(std::string("dataset feature names: ") + e.what());
  }
}

Result<std::vector<std::string>> FeaturesFromText(const std::string& text) {
  try {
    return core::Json::parse(text).get<std::vector<std::string>>();
  } catch (const std::exception& e) {
    return Status::Corrupt(std::string("stored dataset features: ") + e.what());
  }
}

core::Bytes EncodeMapping(const core::Mapping& m) {
  core::Json pairs = core::Json::object(), scalars = core::Json::object();
  for (const auto& [k, v] : m.pairs) pairs[k] = v;
  for (const auto& [k, v] : m.scalars) scalars[k] = v;
  return core::ToCbor({{"pairs", pairs},
                       {"scalars", scalars},
                       {"evidence", core::BinaryMatrix(m.evidence)},
                       {"evidence_rows", m.evidence_rows},
                       {"evidence_cols", m.evidence_cols},
                       {"samples", m.samples}});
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

constexpr const char* kExistingModel =
    "SELECT checksum, file_bytes FROM models WHERE owner = ?1 AND learner = ?2 AND version = ?3";
constexpr const char* kInsertModel =
    "INSERT INTO models(owner, learner, kind, version, schema, checksum, meta, payload, own, status, stored_at_ms, "
    "file_bytes) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)";

// Stores one model whose version the caller found free: a large payload first into its blob file
// (fsynced when `sync`: the commit that follows must not refer to a file a power loss can take), then
// the row. `written` collects the files created, to be removed should the transaction roll back.
Status InsertModel(Stmt& insert, const BlobDir& blobs, const core::WireModel& w, bool own, const std::string& status,
                   bool sync, std::vector<std::string>* written) {
  static const core::Bytes kEmpty;
  std::optional<int64_t> file_bytes;
  if (w.payload.size() >= kFilePayloadBytes) {
    RMX_RETURN_IF_ERROR(blobs.Write(w.checksum, w.payload, sync));
    written->push_back(w.checksum);
    file_bytes = int64_t(w.payload.size());
  }
  return insert.Reset()
      .Bind(w.owner, w.learner, w.kind, w.version, w.schema, w.checksum, BlobRef{w.meta},
            BlobRef{file_bytes ? kEmpty : w.payload}, own, status, NowMs(), file_bytes)
      .Run();
}

// `existing` found this very envelope stored. When its payload file is gone or short (a power loss
// after a commit that did not fsync: docs/operator-guide.md), the copy in hand writes it again.
Status RepairFile(const Stmt& existing, const BlobDir& blobs, const core::WireModel& w, bool sync) {
  if (existing.IsNull(1) || blobs.Holds(w.checksum, uint64_t(existing.Int(1)))) return Status::Ok();
  if (uint64_t(existing.Int(1)) != w.payload.size())
    return Status::Corrupt(core::ModelId(w.owner, w.learner, w.version) + ": stored payload length differs");
  spdlog::warn("store: {}: payload file was missing or short; written again",
               core::ModelId(w.owner, w.learner, w.version));
  return blobs.Write(w.checksum, w.payload, sync);
}

// Runs a transaction that may create blob files (InsertModel); when it fails, those are removed.
Status WithFiles(sqlite3* db, const BlobDir& blobs, Durability d,
                 const std::function<Status(std::vector<std::string>* written)>& body) {
  std::vector<std::string> written;
  Status s = InTransaction(db, [&] { return body(&written); }, d);
  if (!s.ok())
    for (const std::string& name : written) (void)blobs.Remove(name);
  return s;
}

// Removes what no committed row refers to: blob files whose transaction did not commit (a crash
// between the file and the COMMIT, or a prune cut short before its files were removed) and "*.tmp"
// files of writes cut short. `used_sql` selects the names rows refer to. Under the write lock, like
// every write that creates files, so that a second process on the same store never loses a file it
// is about to commit.
Status SweepBlobs(sqlite3* db, const BlobDir& blobs, const char* used_sql) {
  return InTransaction(db, [&]() -> Status {
    std::vector<std::string> names, others;
    RMX_RETURN_IF_ERROR(blobs.List(&names, &others));
    // One scan for every name (checksum has no index of its own).
    std::unordered_set<std::string> used;
    Stmt st(db, used_sql);
    for (;;) {
      RMX_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) break;
      used.insert(st.Text(0));
    }
    long removed = 0;
    for (const std::string& name : names) {
      if (used.count(name)) continue;
      RMX_RETURN_IF_ERROR(blobs.Remove(name));
      removed++;
    }
    for (const std::string& entry : others) {
      const bool tmp = entry.size() > 4 && entry.compare(entry.size() - 4, 4, ".tmp") == 0 &&
                       BlobDir::ValidName(entry.substr(0, entry.size() - 4));
      if (!tmp) {
        spdlog::warn("store: {}/{} is not a blob file of this store; left as it is", blobs.dir(), entry);
        continue;
      }
      RMX_RETURN_IF_ERROR(blobs.RemoveOther(entry));
      removed++;
    }
    if (removed > 0) spdlog::info("store: removed {} unused blob files from {}", removed, blobs.dir());
    return Status::Ok();
  }, Durability::kCrashSafe);
}

}  // namespace

Result<std::unique_ptr<Store>> Store::Open(const std::string& path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                                 nullptr);
  // The handle carries the error message and must be closed even when opening failed.
  std::unique_ptr<sqlite3, int (*)(sqlite3*)> db(raw, sqlite3_close_v2);
  Status s = !db ? Status::Io("cannot allocate a SQLite handle") : rc != SQLITE_OK ? SqlError(db.get(), "open")
                                                                                  : Prepare(db.get());
  if (!s.ok()) return s.Annotate("open store " + path);
  auto root = BlobDir::Open(path + ".blobs");  // only the parent of the two below: it holds no blobs
  if (!root.ok()) return root.status().Annotate("open store " + path);
  // Model payloads of 1 MiB or more leave the page cache once written (blob_dir.h); chunks stay,
  // since assembling a chunked model reads them back within the second.
  auto models = BlobDir::Open(root->dir() + "/models", /*evict_min_bytes=*/1 << 20);
  if (!models.ok()) return models.status().Annotate("open store " + path);
  auto chunks = BlobDir::Open(root->dir() + "/chunks");
  if (!chunks.ok()) return chunks.status().Annotate("open store " + path);
  // What the sweep cannot remove only takes disk space: the store opens anyway.
  for (const auto& [dir, used] :
       {std::pair{&*models, "SELECT checksum FROM models WHERE file_bytes IS NOT NULL"},
        std::pair{&*chunks, "SELECT digest FROM chunks WHERE file_bytes IS NOT NULL"}})
    if (Status swept = SweepBlobs(db.get(), *dir, used); !swept.ok())
      spdlog::warn("store {}: unused blob files left: {}", path, swept.ToString());
  std::unique_ptr<Store> store(new Store(db.release(), path, std::make_unique<BlobDir>(std::move(models).value()),
                                         std::make_unique<BlobDir>(std::move(chunks).value())));
  // SQLite's default threshold (1000 pages). Without the thread, SQLite checkpoints in COMMIT as before.
  auto checkpointer = Checkpointer::Start(path, store->db_, 1000);
  if (checkpointer.ok()) store->checkpointer_ = std::move(checkpointer).value();
  else spdlog::warn("store {}: checkpoints stay in COMMIT: {}", path, checkpointer.status().ToString());
  return store;
}

Store::Store(sqlite3* db, std::string path, std::unique_ptr<BlobDir> model_files, std::unique_ptr<BlobDir> chunk_files)
    : db_(db), path_(std::move(path)), model_files_(std::move(model_files)), chunk_files_(std::move(chunk_files)) {}

Store::~Store() {
  checkpointer_.reset();  // first: closing the last connection then checkpoints and removes the WAL
  sqlite3_close_v2(db_);
}

// --- models ---------------------------------------------------------------------------------------

Status Store::PutModel(const core::WireModel& wire, bool own, const std::string& status) {
  const std::string id = core::ModelId(wire.owner, wire.learner, wire.version);
  // Storing bytes that do not match their checksum would let a damaged copy block the real one.
  if (core::ComputeChecksum(wire) != wire.checksum) return Status::Corrupt(id + ": checksum mismatch");
  std::lock_guard<std::mutex> lock(mu_);
  const Durability d = own ? Durability::kDurable : Durability::kCrashSafe;
  const bool sync = d == Durability::kDurable;
  return WithFiles(db_, *model_files_, d, [&](std::vector<std::string>* written) -> Status {
    Stmt existing(db_, kExistingModel);
    RMX_ASSIGN_OR_RETURN(bool found, existing.Bind(wire.owner, wire.learner, wire.version).Step());
    if (found) {
      if (existing.Text(0) == wire.checksum) return RepairFile(existing, *model_files_, wire, sync);
      return Status::AlreadyExists(id + " is already stored with another checksum");
    }
    Stmt insert(db_, kInsertModel);
    return InsertModel(insert, *model_files_, wire, own, status, sync, written);
  }).Annotate("put model");
}

Status Store::PutReceivedModels(const std::vector<const core::WireModel*>& wires, std::vector<Status>* results) {
  results->assign(wires.size(), Status::Ok());
  if (wires.empty()) return Status::Ok();
  std::lock_guard<std::mutex> lock(mu_);
  static const std::string kReceived = "received";
  Status s = WithFiles(db_, *model_files_, Durability::kCrashSafe, [&](std::vector<std::string>* written) -> Status {
    // Prepared once for the batch; what one model finds in the table includes the ones before it.
    Stmt existing(db_, kExistingModel);
    Stmt insert(db_, kInsertModel);
    for (size_t i = 0; i < wires.size(); i++) {
      const core::WireModel& w = *wires[i];
      RMX_ASSIGN_OR_RETURN(bool found, existing.Reset().Bind(w.owner, w.learner, w.version).Step());
      if (found) {
        if (existing.Text(0) != w.checksum)
          (*results)[i] = Status::AlreadyExists(core::ModelId(w.owner, w.learner, w.version) +
                                                " is already stored with another checksum");
        else (*results)[i] = RepairFile(existing, *model_files_, w, false);
        continue;
      }
      RMX_RETURN_IF_ERROR(InsertModel(insert, *model_files_, w, false, kReceived, false, written));
    }
    return Status::Ok();
  }).Annotate("put " + std::to_string(wires.size()) + " received models");
  if (!s.ok()) results->assign(wires.size(), s);
  return s;
}

Status Store::SetModelStatus(const std::string& owner, const std::string& learner, uint64_t version,
                             const std::string& status) {
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(db_, [&]() -> Status {
    Stmt st(db_, "UPDATE models SET status = ?1 WHERE owner = ?2 AND learner = ?3 AND version = ?4");
    RMX_RETURN_IF_ERROR(st.Bind(status, owner, learner, version).Run());
    if (sqlite3_changes(db_) == 0) return Status::NotFound(core::ModelId(owner, learner, version) + " is not stored");
    return Status::Ok();
  });
}

Result<StoredModel> Store::LatestModel(const std::string& owner, const std::string& learner) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, (std::string("SELECT ") + kModelColumns +
                " FROM models WHERE owner = ?1 AND learner = ?2 ORDER BY version DESC LIMIT 1").c_str());
  RMX_ASSIGN_OR_RETURN(bool found, st.Bind(owner, learner).Step());
  if (!found) return Status::NotFound("no model " + owner + "/" + learner + " is stored");
  return ReadModel(st, model_files_.get());
}

Result<StoredModel> Store::GetModel(const std::string& owner, const std::string& learner, uint64_t version) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, (std::string("SELECT ") + kModelColumns +
                " FROM models WHERE owner = ?1 AND learner = ?2 AND version = ?3").c_str());
  RMX_ASSIGN_OR_RETURN(bool found, st.Bind(owner, learner, version).Step());
  if (!found) return Status::NotFound(core::ModelId(owner, learner, version) + " is not stored");
  return ReadModel(st, model_files_.get());
}

bool Store::HoldsVersion(const std::string& owner, const std::string& learner, uint64_t version) const {
  return MaxVersion(owner, learner) > version || HeldChecksum(owner, learner, version).has_value();
}

std::optional<std::string> Store::HeldChecksum(const std::string& owner, const std::string& learner,
                                               uint64_t version) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT checksum, file_bytes FROM models WHERE owner = ?1 AND learner = ?2 AND version = ?3");
  auto found = st.Bind(owner, learner, version).Step();
  if (!found.ok()) spdlog::error("store: held checksum {}: {}", core::ModelId(owner, learner, version), found.status().ToString());
  if (!found.ok() || !*found) return std::nullopt;
  std::string checksum = st.Text(0);
  if (!st.IsNull(1) && !model_files_->Holds(checksum, uint64_t(st.Int(1)))) return std::nullopt;
  return checksum;
}

uint64_t Store::MaxVersion(const std::string& owner, const std::string& learner) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT coalesce(max(version), 0) FROM models WHERE owner = ?1 AND learner = ?2");
  return uint64_t(OrLog(st.Bind(owner, learner).Scalar(), "max version"));
}

std::vector<StoredModel> Store::LatestModels(const std::string& owner) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_,
          "SELECT m.owner, m.learner, m.kind, m.version, m.schema, m.checksum, m.meta, m.payload, m.own, m.status, "
          "m.stored_at_ms, m.file_bytes FROM models m JOIN (SELECT owner, learner, max(version) AS version FROM models "
          "WHERE ?1 = '' OR owner = ?1 GROUP BY owner, learner) l "
          "ON m.owner = l.owner AND m.learner = l.learner AND m.version = l.version ORDER BY m.owner, m.learner");
  st.Bind(owner);
  return OrLog(ReadModels(st, *model_files_), "latest models");
}

std::vector<StoredModel> Store::LatestModelSummaries(const std::string& owner) const {
  std::lock_guard<std::mutex> lock(mu_);
  // As LatestModels, without reading the blobs: listing 64 MB models must not load them.
  Stmt st(db_,
          "SELECT m.owner, m.learner, m.kind, m.version, m.schema, m.checksum, x'', x'', m.own, m.status, "
          "m.stored_at_ms, NULL, length(m.meta) + coalesce(m.file_bytes, length(m.payload)) FROM models m "
          "JOIN (SELECT owner, learner, max(version) AS version FROM models WHERE ?1 = '' OR owner = ?1 "
          "GROUP BY owner, learner) l "
          "ON m.owner = l.owner AND m.learner = l.learner AND m.version = l.version ORDER BY m.owner, m.learner");
  st.Bind(owner);
  std::vector<StoredModel> out;
  for (;;) {
    auto row = st.Step();
    if (!row.ok()) {
      spdlog::error("store: latest model summaries: {}", row.status().ToString());
      break;
    }
    if (!*row) break;
    auto m = ReadModel(st, nullptr);  // file_bytes is NULL here: no file is read
    if (!m.ok()) continue;
    m->byte_size = uint64_t(st.Int(12));
    out.push_back(std::move(m).value());
  }
  return out;
}

std::vector<StoredModel> Store::ModelHistory(const std::string& owner, const std::string& learner) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, (std::string("SELECT ") + kModelColumns +
                " FROM models WHERE owner = ?1 AND learner = ?2 ORDER BY version").c_str());
  st.Bind(owner, learner);
  return OrLog(ReadModels(st, *model_files_), "model history");
}

// --- datasets -------------------------------------------------------------------------------------

Status Store::AppendDataset(const std::string& name, const core::Dataset& rows) {
  RMX_RETURN_IF_ERROR(rows.Validate().Annotate("append to dataset " + name));
  if (rows.empty()) return Status::Ok();  // as core::Dataset::Append: no rows fix no features
  RMX_ASSIGN_OR_RETURN(std::string features, FeaturesToText(rows.features));
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(db_, [&]() -> Status {
    Stmt known(db_, "SELECT features FROM dataset_features WHERE name = ?1");
    RMX_ASSIGN_OR_RETURN(bool found, known.Bind(name).Step());
    if (!found) {
      RMX_RETURN_IF_ERROR(
          Stmt(db_, "INSERT INTO dataset_features(name, features) VALUES(?1, ?2)").Bind(name, features).Run());
    } else if (known.Text(0) != features) {
      return Status::InvalidArgument("its features are " + known.Text(0) + ", not " + features);
    }
    RMX_ASSIGN_OR_RETURN(int64_t next,
                         Stmt(db_, "SELECT coalesce(max(row) + 1, 0) FROM datasets WHERE name = ?1").Bind(name).Scalar());
    Stmt insert(db_, "INSERT INTO datasets(name, row, label, context_id, x) VALUES(?1, ?2, ?3, ?4, ?5)");
    for (long r = 0; r < rows.size(); r++) {
      // NULL, not "", marks rows appended without context ids, so that they load without them.
      std::optional<std::string> context;
      if (!rows.context_ids.empty()) context = rows.context_ids[size_t(r)];
      RMX_RETURN_IF_ERROR(
          insert.Reset().Bind(name, next + r, rows.labels[size_t(r)], context, EncodeRow(rows.x, r)).Run());
    }
    return Status::Ok();
  }).Annotate("append to dataset " + name);
}

Result<core::Dataset> Store::LoadDataset(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  core::Dataset d;
  // One read transaction, so that the features and rows come from the same snapshot.
  RMX_RETURN_IF_ERROR(Exec(db_, "BEGIN"));
  auto load = [&]() -> Status {
    Stmt known(db_, "SELECT features FROM dataset_features WHERE name = ?1");
    RMX_ASSIGN_OR_RETURN(bool found, known.Bind(name).Step());
    if (!found) return Status::Ok();
    RMX_ASSIGN_OR_RETURN(d.features, FeaturesFromText(known.Text(0)));
    RMX_ASSIGN_OR_RETURN(int64_t n, Stmt(db_, "SELECT count(*) FROM datasets WHERE name = ?1").Bind(name).Scalar());
    d.x.resize(long(n), long(d.features.size()));
    Stmt st(db_, "SELECT label, context_id, x FROM datasets WHERE name = ?1 ORDER BY row");
    st.Bind(name);
    bool any_context = false;
    std::vector<std::string> contexts;
    for (long r = 0;; r++) {
      RMX_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) break;
      const core::Bytes raw = st.Blob(2);
      if (r >= n || raw.size() != d.features.size() * 8)
        return Status::Corrupt("dataset " + name + " row " + std::to_string(r) + " does not match its features");
      DecodeRow(raw, d.x, r);
      d.labels.push_back(st.Text(0));
      any_context = any_context || !st.IsNull(1);
      contexts.push_back(st.Text(1));
    }
    if (long(d.labels.size()) != n) return Status::Corrupt("dataset " + name + " changed while loading");
    if (any_context) d.context_ids = std::move(contexts);
    return Status::Ok();
  };
  Status s = load();
  // Read-only: ending it cannot lose anything, but it must end, or the next BEGIN IMMEDIATE fails.
  if (!Exec(db_, "COMMIT").ok()) (void)Exec(db_, "ROLLBACK");
  if (!s.ok()) return s.Annotate("load dataset " + name);
  return d;
}

long Store::DatasetSize(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  return long(OrLog(Stmt(db_, "SELECT count(*) FROM datasets WHERE name = ?1").Bind(name).Scalar(), "dataset size"));
}

Status Store::ClearDataset(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  // Rows go with their features row (ON DELETE CASCADE); the name may then take other features.
  return InTransaction(db_, [&] {
    return Stmt(db_, "DELETE FROM dataset_features WHERE name = ?1").Bind(name).Run();
  }).Annotate("clear dataset " + name);
}

// --- peers ----------------------------------------------------------------------------------------

Status Store::PutPeer(const PeerRecord& p) {
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(db_, [&] {
    return Stmt(db_,
                "INSERT INTO peers(robot_id, software, incarnation, first_seen_ms, last_seen_ms, announce) "
                "VALUES(?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT(robot_id) DO UPDATE SET software = excluded.software, "
                "incarnation = excluded.incarnation, last_seen_ms = excluded.last_seen_ms, "
                "announce = excluded.announce")
        .Bind(p.robot_id, p.software, p.incarnation, p.first_seen_ms, p.last_seen_ms, p.announce_body)
        .Run();
  }, Durability::kCrashSafe).Annotate("put peer " + p.robot_id);
}

std::vector<PeerRecord> Store::Peers() const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT robot_id, software, incarnation, first_seen_ms, last_seen_ms, announce FROM peers "
               "ORDER BY robot_id");
  auto read = [&]() -> Result<std::vector<PeerRecord>> {
    std::vector<PeerRecord> out;
    for (;;) {
      RMX_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) return out;
      out.push_back({st.Text(0), st.Text(1), uint64_t(st.Int(2)), st.Int(3), st.Int(4), st.Blob(5)});
    }
  };
  return OrLog(read(), "peers");
}

// --- mappings -------------------------------------------------------------------------------------

Status Store::PutMapping(const core::Mapping& mapping) {
  core::Bytes body;
  try {
    body = EncodeMapping(mapping);
  } catch (const std::exception& e) {
    return Status::InvalidArgument("mapping " + mapping.Id() + ": " + e.what());
  }
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(db_, [&]() -> Status {
    Stmt st(db_, "INSERT INTO mappings(peer, kind, version, body) VALUES(?1, ?2, ?3, ?4)");
    Status s = st.Bind(mapping.peer, mapping.kind, mapping.version, body).Run();
    if (!s.ok() && st.ExtendedError() == SQLITE_CONSTRAINT_PRIMARYKEY)
      return Status::AlreadyExists("mapping " + mapping.Id() + " is already stored");
    return s;
  });
}

Result<core::Mapping> Store::LatestMapping(const std::string& peer, const std::string& kind) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT peer, kind, version, body FROM mappings WHERE peer = ?1 AND kind = ?2 "
               "ORDER BY version DESC LIMIT 1");
  RMX_ASSIGN_OR_RETURN(bool found, st.Bind(peer, kind).Step());
  if (!found) return Status::NotFound("no mapping " + peer + ":" + kind + " is stored");
  return DecodeMapping(st);
}

std::vector<core::Mapping> Store::Mappings() const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT peer, kind, version, body FROM mappings ORDER BY peer, kind, version");
  return OrLog(ReadMappings(st), "mappings");
}

// --- meta -----------------------------------------------------------------------------------------

Status Store::PutMeta(const std::string& key, const std::string& value) {
  std::lock_guard<std::mutex> lock(mu_);
  return InTransaction(db_, [&] {
    return Stmt(db_, "INSERT INTO meta(key, value) VALUES(?1, ?2) ON CONFLICT(key) DO UPDATE SET value = excluded.value")
        .Bind(key, value)
        .Run();
  }).Annotate("put meta " + key);
}

std::optional<std::string> Store::GetMeta(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT value FROM meta WHERE key = ?1");
  auto found = st.Bind(key).Step();
  if (!found.ok()) spdlog::error("store: get meta {}: {}", key, found.status().ToString());
  if (!found.ok() || !*found) return std::nullopt;
  return st.Text(0);
}

// ---- chunks ------------------------------------------------------------------------------------

Status Store::PutChunk(const std::string& digest, const core::Bytes& data) { return PutChunks({{digest, data}}); }

Status Store::PutChunks(const std::vector<std::pair<std::string, core::Bytes>>& chunks) {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t now = NowMs();
  return WithFiles(db_, *chunk_files_, Durability::kCrashSafe, [&](std::vector<std::string>* written) -> Status {
    Stmt existing(db_, "SELECT file_bytes FROM chunks WHERE digest = ?1");
    Stmt insert(db_, "INSERT INTO chunks(digest, data, stored_at_ms, file_bytes) VALUES(?1, ?2, ?3, ?4)");
    static const core::Bytes kEmpty;
    for (const auto& [digest, data] : chunks) {
      RMX_ASSIGN_OR_RETURN(bool found, existing.Reset().Bind(digest).Step());
      // Held already: a chunk is fetched only when it was not held or did not read back whole
      // (GetChunk), so its file is written again, as the bytes in hand (their digest verified).
      if (found) {
        if (!existing.IsNull(0)) RMX_RETURN_IF_ERROR(chunk_files_->Write(digest, data, false));
        continue;
      }
      std::optional<int64_t> file_bytes;
      if (data.size() >= kFilePayloadBytes) {
        RMX_RETURN_IF_ERROR(chunk_files_->Write(digest, data, false));
        written->push_back(digest);
        file_bytes = int64_t(data.size());
      }
      RMX_RETURN_IF_ERROR(insert.Reset().Bind(digest, BlobRef{file_bytes ? kEmpty : data}, now, file_bytes).Run());
    }
    return Status::Ok();
  }).Annotate("put " + std::to_string(chunks.size()) + " chunks");
}

std::optional<core::Bytes> Store::GetChunk(const std::string& digest, bool verify) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT data, file_bytes FROM chunks WHERE digest = ?1");
  auto found = st.Bind(digest).Step();
  if (!found.ok()) spdlog::error("store: get chunk {}: {}", digest, found.status().ToString());
  if (!found.ok() || !*found) return std::nullopt;
  if (st.IsNull(1)) return st.Blob(0);
  auto data = chunk_files_->Read(digest, uint64_t(st.Int(1)));
  if (!data.ok()) {
    spdlog::error("store: get chunk {}: {}", digest, data.status().ToString());
    return std::nullopt;
  }
  // A file can keep its length and lose its bytes in a power loss: the digest tells (one SHA-256 of
  // what a chunked transfer assembles; the model's own checksum would only say that some chunk is bad).
  if (verify && core::Sha256Hex(data->data(), data->size()) != digest) {
    spdlog::error("store: get chunk {}: its file does not match its digest", digest);
    return std::nullopt;
  }
  return std::move(data).value();
}

bool Store::HasChunk(const std::string& digest) const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT file_bytes FROM chunks WHERE digest = ?1");
  auto found = st.Bind(digest).Step();
  if (!found.ok() || !*found) return false;
  return st.IsNull(0) || chunk_files_->Holds(digest, uint64_t(st.Int(0)));
}

Status Store::TouchChunks(const std::vector<std::string>& digests) {
  if (digests.empty()) return Status::Ok();
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t now = NowMs();
  return InTransaction(db_, [&]() -> Status {
    Stmt touch(db_, "UPDATE chunks SET stored_at_ms = ?2 WHERE digest = ?1");
    for (const std::string& d : digests) RMX_RETURN_IF_ERROR(touch.Reset().Bind(d, now).Run());
    return Status::Ok();
  }, Durability::kCrashSafe).Annotate("touch " + std::to_string(digests.size()) + " chunks");
}

Result<Store::ChunkTally> Store::PruneChunks(int64_t unused_since_ms, const std::set<std::string>& keep) {
  std::lock_guard<std::mutex> lock(mu_);
  ChunkTally pruned;
  std::vector<std::string> files;  // of the deleted rows, removed once their deletion is committed
  Status s = InTransaction(db_, [&]() -> Status {
    Stmt old(db_, "SELECT digest, coalesce(file_bytes, length(data)), file_bytes IS NOT NULL FROM chunks "
                  "WHERE stored_at_ms < ?1");
    old.Bind(unused_since_ms);
    Stmt del(db_, "DELETE FROM chunks WHERE digest = ?1");
    std::vector<std::pair<std::string, bool>> gone;  // digest, has a file
    for (;;) {
      RMX_ASSIGN_OR_RETURN(bool row, old.Step());
      if (!row) break;
      std::string digest = old.Text(0);
      if (keep.count(digest)) continue;
      pruned.chunks++;
      pruned.bytes += uint64_t(old.Int(1));
      gone.emplace_back(std::move(digest), old.Int(2) != 0);
    }
    for (const auto& [digest, file] : gone) {
      RMX_RETURN_IF_ERROR(del.Reset().Bind(digest).Run());
      if (file) files.push_back(digest);
    }
    return Status::Ok();
  }, Durability::kCrashSafe).Annotate("prune chunks");
  if (!s.ok()) return s;
  // A crash before this leaves files no row refers to, which the next Open removes.
  for (const std::string& name : files)
    if (Status r = chunk_files_->Remove(name); !r.ok()) spdlog::warn("store: prune chunk: {}", r.ToString());
  return pruned;
}

Store::ChunkTally Store::ChunkUsage() const {
  std::lock_guard<std::mutex> lock(mu_);
  Stmt st(db_, "SELECT count(*), coalesce(sum(coalesce(file_bytes, length(data))), 0) FROM chunks");
  ChunkTally t;
  auto row = st.Step();
  if (!row.ok()) spdlog::error("store: chunk usage: {}", row.status().ToString());
  if (!row.ok() || !*row) return t;
  t.chunks = long(st.Int(0));
  t.bytes = uint64_t(st.Int(1));
  return t;
}

// ---- shared-context observations -------------------------------------------------------------

namespace {

// Records of a table bounded per robot (contexts, certainties), put in one transaction, each as if
// after the ones before it: the record takes its robot's next seq through `next`, is upserted by
// `upsert(stmt, record, seq, i)` and the robot's oldest beyond `keep` are removed by `trim`.
// `results` holds each record's own error (set by the caller, kept) or the transaction's.
template <typename Record, typename Upsert>
Status PutBounded(sqlite3* db, const std::vector<Record>& records, long keep, std::vector<Status>* results,
                  const char* next_sql, const char* upsert_sql, const char* trim_sql, const Upsert& upsert,
                  const std::string& what) {
  if (std::none_of(results->begin(), results->end(), [](const Status& s) { return s.ok(); })) return Status::Ok();
  Status s = InTransaction(db, [&]() -> Status {
    // Prepared once for the batch.
    Stmt next(db, next_sql), put(db, upsert_sql), trim(db, trim_sql);
    for (size_t i = 0; i < records.size(); i++) {
      if (!(*results)[i].ok()) continue;
      const Record& r = records[i];
      RMX_ASSIGN_OR_RETURN(int64_t seq, next.Reset().Bind(r.robot).Scalar());
      RMX_RETURN_IF_ERROR(upsert(put.Reset(), r, seq, i).Run());
      RMX_RETURN_IF_ERROR(trim.Reset().Bind(r.robot, seq - int64_t(keep)).Run());  // the oldest go first
    }
    return Status::Ok();
  }, Durability::kCrashSafe).Annotate("put " + std::to_string(records.size()) + " " + what);
  if (!s.ok()) results->assign(records.size(), s);
  return s;
}

}  // namespace

Status Store::PutContext(const ContextRecord& c, long keep_per_robot) {
  std::vector<Status> results;
  Status s = PutContexts({c}, keep_per_robot, &results);
  return s.ok() ? results[0] : s;
}

Status Store::PutContexts(const std::vector<ContextRecord>& records, long keep_per_robot, std::vector<Status>* results) {
  results->assign(records.size(), Status::Ok());
  std::vector<core::Bytes> bodies(records.size());
  for (size_t i = 0; i < records.size(); i++) {
    const ContextRecord& c = records[i];
    if (c.names.size() != c.values.size()) {
      (*results)[i] = Status::InvalidArgument("context names and values differ in length")
                          .Annotate("put context " + c.robot + "/" + c.context_id);
      continue;
    }
    bodies[i] = core::ToCbor({{"names", c.names}, {"values", core::BinaryDoubles(c.values.data(), c.values.size())}});
  }
  std::lock_guard<std::mutex> lock(mu_);
  return PutBounded(
      db_, records, keep_per_robot, results, "SELECT coalesce(max(seq), 0) + 1 FROM contexts WHERE robot = ?1",
      "INSERT INTO contexts(robot, context_id, seq, stamp_ms, body) VALUES(?1, ?2, ?3, ?4, ?5) "
      "ON CONFLICT(robot, context_id) DO UPDATE SET seq = excluded.seq, stamp_ms = excluded.stamp_ms, body = excluded.body",
      "DELETE FROM contexts WHERE robot = ?1 AND seq <= ?2",
      [&](Stmt& put, const ContextRecord& c, int64_t seq, size_t i) -> Stmt& {
        return put.Bind(c.robot, c.context_id, seq, c.stamp_ms, bodies[i]);
      },
      "contexts");
}

std::vector<ContextRecord> Store::Contexts(const std::string& robot) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ContextRecord> out;
  Stmt st(db_, "SELECT context_id, stamp_ms, body FROM contexts WHERE robot = ?1 ORDER BY seq");
  st.Bind(robot);
  for (;;) {
    auto row = st.Step();
    if (!row.ok()) {
      spdlog::error("store: contexts of {}: {}", robot, row.status().ToString());
      break;
    }
    if (!*row) break;
    ContextRecord c;
    c.robot = robot;
    c.context_id = st.Text(0);
    c.stamp_ms = st.Int(1);
    auto body = core::FromCbor(st.Blob(2));
    if (!body.ok()) continue;
    auto names = core::StringsField(*body, "names");
    auto values_json = core::Field(*body, "values");
    if (!names.ok() || !values_json.ok()) continue;
    auto values = core::ReadDoubles(**values_json, "values");
    if (!values.ok() || values->size() != names->size()) continue;
    c.names = std::move(names).value();
    c.values = std::move(values).value();
    out.push_back(std::move(c));
  }
  return out;
}

long Store::ContextCount(const std::string& robot) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto n = Stmt(db_, "SELECT count(*) FROM contexts WHERE robot = ?1").Bind(robot).Scalar();
  return n.ok() ? long(*n) : 0;
}

// ---- history ---------------------------------------------------------------------------------

Result<long> Store::PruneVersions(const std::string& owner, const std::string& learner, long keep) {
  if (keep < 1) return Status::InvalidArgument("keep at least one version");
  std::lock_guard<std::mutex> lock(mu_);
  long deleted = 0;
  std::vector<std::string> files;  // of the deleted rows, removed once their deletion is committed
  Status s = InTransaction(db_, [&]() -> Status {
    RMX_ASSIGN_OR_RETURN(int64_t max, Stmt(db_, "SELECT coalesce(max(version), 0) FROM models WHERE owner = ?1 AND learner = ?2")
                                          .Bind(owner, learner).Scalar());
    Stmt with_file(db_, "SELECT checksum FROM models WHERE owner = ?1 AND learner = ?2 AND version <= ?3 AND "
                        "file_bytes IS NOT NULL");
    with_file.Bind(owner, learner, max - int64_t(keep));
    for (;;) {
      RMX_ASSIGN_OR_RETURN(bool row, with_file.Step());
      if (!row) break;
      files.push_back(with_file.Text(0));
    }
    RMX_RETURN_IF_ERROR(Stmt(db_, "DELETE FROM models WHERE owner = ?1 AND learner = ?2 AND version <= ?3")
                            .Bind(owner, learner, max - int64_t(keep)).Run());
    deleted = long(sqlite3_changes(db_));
    return Status::Ok();
  }).Annotate("prune " + owner + "/" + learner);
  if (!s.ok()) return s;
  // A crash before this leaves files no row refers to, which the next Open removes.
  for (const std::string& name : files)
    if (Status r = model_files_->Remove(name); !r.ok())
      spdlog::warn("store: prune {}/{}: {}", owner, learner, r.ToString());
  return deleted;
}

// ---- shared-context certainty scores ---------------------------------------------------------

Status Store::PutCertainty(const CertaintyRecord& c, long keep_per_robot) {
  std::vector<Status> results;
  Status s = PutCertainties({c}, keep_per_robot, &results);
  return s.ok() ? results[0] : s;
}

Status Store::PutCertainties(const std::vector<CertaintyRecord>& records, long keep_per_robot,
                             std::vector<Status>* results) {
  results->assign(records.size(), Status::Ok());
  for (size_t i = 0; i < records.size(); i++) {
    const CertaintyRecord& c = records[i];
    if (!std::isfinite(c.prediction) || !std::isfinite(c.certainty))
      (*results)[i] = Status::InvalidArgument("certainty record holds a non-finite number")
                          .Annotate("put certainty " + c.robot + "/" + c.learner + "/" + c.context_id);
  }
  std::lock_guard<std::mutex> lock(mu_);
  return PutBounded(
      db_, records, keep_per_robot, results, "SELECT coalesce(max(seq), 0) + 1 FROM certainties WHERE robot = ?1",
      "INSERT INTO certainties(robot, learner, context_id, seq, stamp_ms, prediction, certainty) "
      "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7) ON CONFLICT(robot, learner, context_id) DO UPDATE SET "
      "seq = excluded.seq, stamp_ms = excluded.stamp_ms, prediction = excluded.prediction, certainty = excluded.certainty",
      "DELETE FROM certainties WHERE robot = ?1 AND seq <= ?2",
      [](Stmt& put, const CertaintyRecord& c, int64_t seq, size_t) -> Stmt& {
        return put.Bind(c.robot, c.learner, c.context_id, seq, c.stamp_ms, c.prediction, c.certainty);
      },
      "certainties");
}

std::vector<CertaintyRecord> Store::Certainties(const std::string& robot) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<CertaintyRecord> out;
  Stmt st(db_, "SELECT learner, context_id, stamp_ms, prediction, certainty FROM certainties WHERE robot = ?1 ORDER BY seq");
  st.Bind(robot);
  for (;;) {
    auto row = st.Step();
    if (!row.ok()) {
      spdlog::error("store: certainties of {}: {}", robot, row.status().ToString());
      break;
    }
    if (!*row) break;
    out.push_back({robot, st.Text(0), st.Text(1), st.Int(2), st.Real(3), st.Real(4)});
  }
  return out;
}

long Store::CertaintyCount(const std::string& robot) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto n = Stmt(db_, "SELECT count(*) FROM certainties WHERE robot = ?1").Bind(robot).Scalar();
  return n.ok() ? long(*n) : 0;
}

}  // namespace rmx::store
