#include "sync/transfer_book.h"

#include <algorithm>
#include <chrono>

namespace rmx::sync {

TransferBook::TransferBook(Options options) : options_(std::move(options)) {}

int64_t TransferBook::Now() const {
  if (options_.now_ms) return options_.now_ms();
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int64_t TransferBook::Wall() const {
  if (options_.wall_ms) return options_.wall_ms();
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void TransferBook::Begin(const std::string& owner, const std::string& learner, const std::string& kind,
                         uint64_t version, uint64_t bytes_total, uint64_t chunks_total, uint64_t bytes_held,
                         uint64_t chunks_held) {
  const int64_t now = Now(), wall = Wall();
  std::lock_guard<std::mutex> lock(mu_);
  const Key key{owner, learner, version};
  if (auto it = active_.find(key); it != active_.end())
    Finish(it, "failed", "replaced by another manifest of the same version");
  Entry e;
  e.row.owner = owner;
  e.row.learner = learner;
  e.row.kind = kind;
  e.row.version = version;
  e.row.bytes_total = bytes_total;
  e.row.chunks_total = chunks_total;
  e.row.bytes_held = e.row.bytes_reused = bytes_held;
  e.row.chunks_held = chunks_held;
  e.row.started_ms = e.row.last_progress_ms = wall;
  e.row.state = "fetching";
  e.started = e.last_progress = now;
  e.samples.emplace_back(now, bytes_held);
  active_[key] = std::move(e);
}

void TransferBook::Held(const std::string& owner, const std::string& learner, uint64_t version, uint64_t bytes_held,
                        uint64_t chunks_held) {
  const int64_t now = Now(), wall = Wall();
  std::lock_guard<std::mutex> lock(mu_);
  auto it = active_.find(Key{owner, learner, version});
  if (it == active_.end()) return;
  Entry& e = it->second;
  if (bytes_held > e.row.bytes_held) {
    e.last_progress = now;
    e.row.last_progress_ms = wall;
  }
  if (bytes_held < e.row.bytes_total) e.row.state = "fetching";  // also back from verifying (a chunk was lost)
  e.row.bytes_held = bytes_held;
  e.row.chunks_held = chunks_held;
  e.samples.emplace_back(now, bytes_held);
  // Keep one sample at or before the window's start: the amount held then is the rate's base.
  while (e.samples.size() >= 2 && e.samples[1].first <= now - options_.window_ms) e.samples.pop_front();
}

void TransferBook::Verifying(const std::string& owner, const std::string& learner, uint64_t version) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = active_.find(Key{owner, learner, version});
  if (it != active_.end()) it->second.row.state = "verifying";
}

void TransferBook::Done(const std::string& owner, const std::string& learner, uint64_t version) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = active_.find(Key{owner, learner, version});
  if (it != active_.end()) Finish(it, "done", "");
}

void TransferBook::Failed(const std::string& owner, const std::string& learner, uint64_t version,
                          const std::string& reason) {
  const int64_t now = Now(), wall = Wall();
  std::lock_guard<std::mutex> lock(mu_);
  auto it = active_.find(Key{owner, learner, version});
  if (it != active_.end()) return Finish(it, "failed", reason);
  TransferRow row;
  row.owner = owner;
  row.learner = learner;
  row.version = version;
  row.started_ms = row.last_progress_ms = row.finished_ms = wall;
  row.state = "failed";
  row.reason = reason;
  finished_.emplace_front(now, std::move(row));
  Prune(now);
}

void TransferBook::Finish(std::map<Key, Entry>::iterator it, const std::string& state, const std::string& reason) {
  const int64_t now = Now(), wall = Wall();
  Entry& e = it->second;
  TransferRow row = e.row;
  row.state = state;
  row.reason = reason;
  row.finished_ms = wall;
  const double seconds = double(now - e.started) / 1000.0;
  row.bytes_per_s = seconds > 0 ? double(row.bytes_held - std::min(row.bytes_held, row.bytes_reused)) / seconds : 0;
  row.eta_s = state == "done" ? 0 : -1;
  finished_.emplace_front(now, std::move(row));
  active_.erase(it);
  Prune(now);
}

void TransferBook::Prune(int64_t now) {
  while (!finished_.empty() &&
         (finished_.size() > options_.keep_finished || now - finished_.back().first > options_.keep_finished_ms))
    finished_.pop_back();
}

TransferRow TransferBook::Row(const Entry& e, int64_t now) const {
  TransferRow row = e.row;
  if (row.state == "fetching" && now - e.last_progress > options_.stall_ms) row.state = "stalled";
  // Bytes held at the window's start: the last sample at or before it (else the first, at Begin).
  const int64_t from = now - options_.window_ms;
  auto base = e.samples.front();
  for (const auto& s : e.samples)
    if (s.first <= from) base = s;
  const int64_t dt = now - std::max(base.first, from);
  row.bytes_per_s = dt > 0 && row.bytes_held > base.second ? double(row.bytes_held - base.second) * 1000.0 / double(dt) : 0;
  if (row.bytes_held >= row.bytes_total) row.eta_s = 0;
  else row.eta_s = row.bytes_per_s > 0 ? double(row.bytes_total - row.bytes_held) / row.bytes_per_s : -1;
  return row;
}

std::vector<TransferRow> TransferBook::Snapshot() const {
  const int64_t now = Now();
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::pair<int64_t, TransferRow>> flying;
  for (const auto& [key, e] : active_) flying.emplace_back(e.started, Row(e, now));
  std::stable_sort(flying.begin(), flying.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<TransferRow> out;
  for (auto& [t, row] : flying) out.push_back(std::move(row));
  size_t kept = 0;
  for (const auto& [t, row] : finished_)
    if (kept < options_.keep_finished && now - t <= options_.keep_finished_ms) out.push_back(row), kept++;
  return out;
}

size_t TransferBook::InFlight() const {
  std::lock_guard<std::mutex> lock(mu_);
  return active_.size();
}

}  // namespace rmx::sync
