#include "store/checkpointer.h"

#include <spdlog/spdlog.h>

namespace rmx::store {

Result<std::unique_ptr<Checkpointer>> Checkpointer::Start(const std::string& path, sqlite3* writer, int pages) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status s = Status::Io(std::string("open checkpoint connection: ") + (db ? sqlite3_errmsg(db) : "out of memory"));
    sqlite3_close_v2(db);
    return s;
  }
  sqlite3_busy_timeout(db, 1000);
  // FULL: the checkpoint fsyncs the WAL before it copies and the database file after.
  sqlite3_exec(db, "PRAGMA synchronous = FULL", nullptr, nullptr, nullptr);
  std::unique_ptr<Checkpointer> c(new Checkpointer(db, writer, pages));
  sqlite3_wal_hook(writer, &Checkpointer::OnCommit, c.get());  // replaces SQLite's auto-checkpoint hook
  c->thread_ = std::thread([p = c.get()] { p->Run(); });
  return c;
}

Checkpointer::~Checkpointer() {
  sqlite3_wal_hook(writer_, nullptr, nullptr);
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  sqlite3_close_v2(db_);
}

int Checkpointer::OnCommit(void* self, sqlite3* writer, const char* schema, int wal_pages) {
  auto* c = static_cast<Checkpointer*>(self);
  if (wal_pages < c->pages_) return SQLITE_OK;
  if (wal_pages >= 16 * c->pages_)  // far behind: back-pressure on the writer, as SQLite's default does
    (void)sqlite3_wal_checkpoint_v2(writer, schema, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
  {
    std::lock_guard<std::mutex> lock(c->mu_);
    c->due_ = true;
  }
  c->cv_.notify_one();
  return SQLITE_OK;
}

void Checkpointer::Run() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return due_ || stop_; });
    if (stop_) return;
    due_ = false;
    lock.unlock();
    int log = 0, copied = 0;
    const int rc = sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log, &copied);
    if (rc != SQLITE_OK && rc != SQLITE_BUSY) spdlog::warn("store: checkpoint: {}", sqlite3_errmsg(db_));
    done_++;
    lock.lock();
  }
}

}  // namespace rmx::store
