// Records checked on a serial executor and waiting to be stored together: the first one queued posts
// a commit task, and every record queued until that task runs goes into the same commit (one store
// transaction), at most `max` (a full queue commits at once). Records are queued in the order the
// executor checked them, so checks keep the order of the executor's other tasks (an announce before,
// a departure after) and only the commit is deferred. Add and Flush run on the executor's thread.
// When the executor takes no more tasks (stopping), Add commits at once.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "executor.h"

namespace rmx::daemon {

template <typename Record>
class CommitQueue {
 public:
  using Commit = std::function<void(std::vector<Record>&& records)>;
  CommitQueue(Executor* executor, size_t max, Commit commit)
      : executor_(executor), max_(max < 1 ? 1 : max), commit_(std::move(commit)) {}
  CommitQueue(const CommitQueue&) = delete;
  CommitQueue& operator=(const CommitQueue&) = delete;

  void Add(Record&& r) {
    waiting_.push_back(std::move(r));
    if (waiting_.size() >= max_) return Flush();
    if (waiting_.size() == 1 && !executor_->Post([this] { Flush(); })) Flush();
  }
  // Commits what waits (nothing when a full queue committed it already).
  void Flush() {
    if (waiting_.empty()) return;
    std::vector<Record> records;
    records.swap(waiting_);
    commit_(std::move(records));
  }
  size_t Waiting() const { return waiting_.size(); }

 private:
  Executor* executor_;
  const size_t max_;
  Commit commit_;
  std::vector<Record> waiting_;
};

}  // namespace rmx::daemon
