// Progress accounting of incoming chunked transfers, for people (rmxctl transfers, watch): per
// transfer the bytes and chunks held of the total (chunks found in the store count as held), the
// rate over a recent window, an estimate of the time left, and its state: fetching, stalled (no
// chunk for `stall_ms`), verifying (every chunk held, the envelope being checked), done, or failed
// with a reason. Finished transfers are kept for a while (the newest `keep_finished`, for at most
// `keep_finished_ms`). The caller reports what happened; the book only keeps time and arithmetic,
// so it can be tested without DDS. Thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

namespace rmx::sync {

struct TransferRow {
  std::string owner, learner, kind;
  uint64_t version = 0;
  uint64_t bytes_total = 0, bytes_held = 0;
  uint64_t bytes_reused = 0;  // held when the transfer began (earlier versions, interrupted transfers)
  uint64_t chunks_total = 0, chunks_held = 0;
  double bytes_per_s = 0;     // over the last `window_ms` (in flight); over the whole transfer (done)
  double eta_s = -1;          // time left at that rate; -1 unknown (no progress in the window)
  int64_t started_ms = 0;     // wall clock, ms since the epoch
  int64_t last_progress_ms = 0;
  int64_t finished_ms = 0;    // 0 while in flight
  std::string state;          // fetching, stalled, verifying, done, failed
  std::string reason;         // why it failed
  double Fraction() const { return bytes_total ? double(bytes_held) / double(bytes_total) : 1.0; }
};

class TransferBook {
 public:
  struct Options {
    int64_t window_ms = 5000;        // rate window
    int64_t stall_ms = 5000;         // fetching without a new chunk this long = stalled
    size_t keep_finished = 8;
    int64_t keep_finished_ms = 10 * 60 * 1000;
    std::function<int64_t()> now_ms;   // monotonic; empty = steady_clock
    std::function<int64_t()> wall_ms;  // for started/last-progress times; empty = system_clock
  };
  TransferBook() : TransferBook(Options()) {}
  explicit TransferBook(Options options);

  // A transfer begins with `bytes_held` in `chunks_held` of its chunks already in the store. A
  // transfer of the same model and version still in flight is replaced (recorded as failed).
  void Begin(const std::string& owner, const std::string& learner, const std::string& kind, uint64_t version,
             uint64_t bytes_total, uint64_t chunks_total, uint64_t bytes_held, uint64_t chunks_held);
  // Now holding this much (absolute: a chunk the store lost goes back down). Counts as progress
  // when it grew.
  void Held(const std::string& owner, const std::string& learner, uint64_t version, uint64_t bytes_held,
            uint64_t chunks_held);
  // Every chunk held; the reassembled envelope is being verified.
  void Verifying(const std::string& owner, const std::string& learner, uint64_t version);
  void Done(const std::string& owner, const std::string& learner, uint64_t version);
  // Also for a transfer never begun (a malformed manifest): it is recorded as failed.
  void Failed(const std::string& owner, const std::string& learner, uint64_t version, const std::string& reason);

  // In flight first (oldest first), then finished (newest first).
  std::vector<TransferRow> Snapshot() const;
  size_t InFlight() const;

 private:
  using Key = std::tuple<std::string, std::string, uint64_t>;
  struct Entry {
    TransferRow row;
    int64_t started = 0, last_progress = 0;  // monotonic ms
    std::deque<std::pair<int64_t, uint64_t>> samples;  // (monotonic ms, bytes held), oldest first
  };
  int64_t Now() const;
  int64_t Wall() const;
  TransferRow Row(const Entry& e, int64_t now) const;  // mu_ held
  void Finish(std::map<Key, Entry>::iterator it, const std::string& state, const std::string& reason);  // mu_ held
  void Prune(int64_t now);  // mu_ held

  const Options options_;
  mutable std::mutex mu_;
  std::map<Key, Entry> active_;
  std::deque<std::pair<int64_t, TransferRow>> finished_;  // (monotonic ms finished, row), newest first
};

}  // namespace rmx::sync
