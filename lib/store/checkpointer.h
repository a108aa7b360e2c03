// Copies the store's write-ahead log back into the database file on a thread of its own, so that the
// thread that commits (rmxd's intake) only appends to the WAL. SQLite does this copy ("checkpoint") by
// default inside the COMMIT that grows the WAL past 1000 pages: then every byte of a received model
// was written twice, read once and fsynced on the committing thread (docs/performance.md, run 4).
// Checkpoints are PASSIVE: they never block a writer or a reader, and a SIGKILL in the middle of one
// is recovered by SQLite like any other (the WAL stays valid until it is reset).
#pragma once

#include <sqlite3.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/status.h"

namespace rmx::store {

class Checkpointer {
 public:
  // Opens a second connection to the WAL-mode database at `path`, turns off `writer`'s checkpoints
  // in COMMIT (through its WAL hook) and starts the thread, which checkpoints once a commit leaves
  // `pages` or more in the WAL. Should the thread fall 16x behind, the writer checkpoints itself
  // (passively) as SQLite would. kIo when the connection cannot be opened.
  static Result<std::unique_ptr<Checkpointer>> Start(const std::string& path, sqlite3* writer, int pages);
  // Detaches from the writer, finishes a running checkpoint, stops the thread, closes the connection.
  ~Checkpointer();
  Checkpointer(const Checkpointer&) = delete;
  Checkpointer& operator=(const Checkpointer&) = delete;

  uint64_t checkpoints() const { return done_; }  // completed checkpoint calls (tests)

 private:
  Checkpointer(sqlite3* db, sqlite3* writer, int pages) : db_(db), writer_(writer), pages_(pages) {}
  static int OnCommit(void* self, sqlite3* writer, const char* schema, int wal_pages);
  void Run();

  sqlite3* db_;      // this thread's connection
  sqlite3* writer_;  // the store's connection (its hook points here)
  const int pages_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool due_ = false;
  bool stop_ = false;
  std::atomic<uint64_t> done_{0};
  std::thread thread_;
};

}  // namespace rmx::store
