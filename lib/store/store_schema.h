// The store file's schema: checking a file is an rmx store of a schema this build reads, creating or
// upgrading its tables, and sweeping blob files no committed row refers to (not part of the API).
#pragma once

#include <sqlite3.h>

#include <cstdint>

#include "core/status.h"
#include <functional>
#include <string>
#include <vector>

#include "store/blob_dir.h"
#include "store/statement.h"

namespace rmx::store {

// Payloads of this size or more go to a file of their own in the blob directory (blob_dir.h) instead
// of into SQLite, where WAL and checkpoint write every byte twice and read it back once.
inline constexpr uint64_t kFilePayloadBytes = 32 * 1024;

// Checks the file is an rmx store, then sets the per-connection pragmas and creates (or upgrades) the
// schema. kCorrupt for a file that is not an rmx store (or, when it must be upgraded, fails its
// integrity check), kUnsupported for a newer schema; a refused file is not modified.
Status PrepareSchema(sqlite3* db);

// SQLite's full integrity check (every page, every index entry against its row): the problems found,
// at most 20; none when the file is sound. kCorrupt / kIo when the check cannot run.
Result<std::vector<std::string>> IntegrityProblems(sqlite3* db);
// "integrity check failed (N problems): <the first three>".
std::string IntegrityMessage(const std::vector<std::string>& problems);

// Removes what no committed row refers to in `blobs`; `used_sql` selects the names rows refer to.
Status SweepBlobs(sqlite3* db, const BlobDir& blobs, const char* used_sql);

// Runs a transaction that may create blob files (`body` lists them in `written`); when it fails,
// those are removed.
Status WithFiles(sqlite3* db, const BlobDir& blobs, Durability d,
                 const std::function<Status(std::vector<std::string>* written)>& body);

}  // namespace rmx::store
