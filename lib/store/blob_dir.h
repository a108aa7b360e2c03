// A directory of immutable files, one per large blob, named by the lowercase hex SHA-256 that
// identifies it (a model envelope's checksum). The store keeps large model payloads here instead of in
// SQLite, so that each received byte is written once: a blob in SQLite's WAL is written again, and read
// back, when the WAL is checkpointed into the database file (docs/performance.md, run 7).
//
// Write() goes to "<name>.tmp" and renames it, so a file under its final name is always whole after a
// SIGKILL. With sync, the file and then the directory are fsynced before Write() returns (what a
// durable commit needs before it refers to the file); without, a power loss may leave the file short
// or missing, which Read() reports as kCorrupt. Not thread-safe: the store calls it under its mutex.
//
// With evict_min_bytes, a file of that size or more leaves the page cache once the kernel has
// written it out: Write() starts the file's writeback and asks the kernel to drop the previous such
// file's pages (those already written; any still in flight stay cached, as any file's would).
// Received model payloads are written once and read back rarely, so caching each one only grows the
// page cache by every model received; on the project's VM copying into fresh page-cache pages cost
// 0.7-1.1 ms of CPU per MB, into recycled ones 0.2, while starting writeback costs a fixed ~50 us per
// file, which is why small files are left alone (docs/performance.md, run 10). It is a hint: where
// the kernel ignores it (tmpfs) nothing changes, and no error of it fails a write.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/status.h"

namespace rmx::store {

class BlobDir {
 public:
  // Creates the directory when missing (its parent must exist). kIo when it cannot be created or
  // is not a directory.
  // evict_min_bytes 0: no file leaves the page cache early.
  static Result<BlobDir> Open(std::string dir, uint64_t evict_min_bytes = 0);

  // kInvalidArgument for a name that is not 64 lowercase hex digits; kIo when writing fails (then
  // nothing is left under the name's final path that was not there before).
  Status Write(const std::string& name, const core::Bytes& data, bool sync) const;
  // The whole file. kNotFound when it does not exist; kCorrupt when its length is not `size`.
  Result<core::Bytes> Read(const std::string& name, uint64_t size) const;
  // true when the file exists with exactly `size` bytes.
  bool Holds(const std::string& name, uint64_t size) const;
  // Removes the file; a missing one is Ok.
  Status Remove(const std::string& name) const;
  // Names of the finished files (valid names only), and separately every other entry: leftover
  // "*.tmp" files of writes cut short, or names that are not ours.
  Status List(std::vector<std::string>* names, std::vector<std::string>* others) const;
  // Removes an entry List() returned in `others` (a plain file only).
  Status RemoveOther(const std::string& entry) const;

  static bool ValidName(const std::string& name);
  const std::string& dir() const { return dir_; }

 private:
  BlobDir(std::string dir, uint64_t evict_min_bytes) : dir_(std::move(dir)), evict_min_bytes_(evict_min_bytes) {}
  std::string PathOf(const std::string& name) const { return dir_ + "/" + name; }
  // Drops what of the previous unsynced file's pages is written out, and remembers `path` (empty:
  // none) as the next one.
  void EvictPrevious(const std::string& path) const;
  std::string dir_;
  uint64_t evict_min_bytes_ = 0;
  mutable std::string previous_;  // the last file to evict written without sync, whose pages may still be dirty
};

}  // namespace rmx::store
