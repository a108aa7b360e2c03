// The sending side of chunked model transfer: offers large models as a manifest (rmx/ModelManifest)
// and answers chunk requests from peers, one sender thread, each requester limited to its own
// bandwidth budget so one large transfer cannot starve a peer's other traffic. A chunk asked for by a
// robot that reads rmx/SharedChunk is written there once for all such robots that asked (they take
// every chunk they lack), so N receivers of one model cost the sender one model, not N; a robot
// without that reader (protocol 2) is sent its own copy on rmx/Chunk. Thread-safe.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "core/chunking.h"
#include "core/model.h"
#include "net/bus.h"

namespace rmx::sync {

// Named counters, e.g. the daemon's Stats::Inc.
using Counter = std::function<void(const std::string& name, uint64_t by)>;

struct ServerOptions {
  uint64_t peer_budget_bytes_per_s = 0;  // per requester; 0 = unlimited
  size_t keep_versions = 2;               // offered versions kept servable per (owner, learner)
  core::ChunkParams params;
  // A chunk written on rmx/SharedChunk reached every robot whose reader of it was matched then. A
  // request for it from one of them that arrives within this long was sent before the chunk came (its
  // fetcher took it, or keeps it until the manifest comes: FetcherOptions::unclaimed_ms) and is not
  // served again; one that still lacks it later asks again (retry) and is served.
  int shared_repeat_ms = 500;
};

// What one requester has been sent (rmxctl transfers, the sending side).
struct ServedRow {
  std::string requester;
  std::string model;            // owner/learner@version of its latest request
  uint64_t chunks_sent = 0, bytes_sent = 0;
  uint64_t chunks_queued = 0, bytes_queued = 0;  // asked for, not sent yet (paced by the budget)
  int64_t last_request_ms = 0, last_sent_ms = 0;  // wall clock, ms since the epoch; 0 = never
};

class ChunkServer {
 public:
  // `bus` must outlive the server.
  ChunkServer(net::Bus* bus, ServerOptions options, Counter count);
  ~ChunkServer();  // stops the sender thread; queued chunks are not sent
  ChunkServer(const ChunkServer&) = delete;
  ChunkServer& operator=(const ChunkServer&) = delete;

  // Splits the payload, keeps it servable and publishes the manifest; the write's Status.
  Status Offer(const core::WireModel& wire);
  // Call from the bus thread: only queues.
  void OnRequest(net::ChunkRequestMsg&& request);

  uint64_t bytes_served() const;
  // One row per requester since the server started, the most recently active first.
  std::vector<ServedRow> Served() const;
  // Milliseconds since the last request arrived or chunk was sent, 0 while chunks are queued.
  int64_t IdleMs() const;

 private:
  struct Slice {
    std::shared_ptr<const core::Bytes> payload;
    size_t offset = 0, size = 0;
  };
  struct Peer {
    std::deque<std::string> queue;            // in request order; entries no longer in `queued` are skipped
    std::unordered_set<std::string> queued;   // what is still to be sent to it
    double tokens = 0;
    uint64_t chunks_sent = 0, bytes_sent = 0;
    std::string model;
    int64_t last_request_ms = 0, last_sent_ms = 0;
    std::chrono::steady_clock::time_point refilled = std::chrono::steady_clock::now();
  };
  // One chunk to write: to `recipients` (requesters whose queue held it), shared or to recipients[0].
  struct Send {
    std::string digest;
    Slice slice;
    bool shared = false;
    std::vector<std::string> recipients;
  };
  struct SharedWrite {
    std::chrono::steady_clock::time_point at;
    std::vector<std::string> robots;  // whose rmx/SharedChunk reader was matched
  };
  void Run();
  void Reindex();  // mu_ held
  // Round robin over requesters with work and budget (mu_ held); none: `wait` says how long until one.
  std::optional<Send> PickNext(std::chrono::steady_clock::duration* wait);
  void Account(const Send& send, const Status& written);  // mu_ held
  void RefreshSharers(std::unique_lock<std::mutex>& lock);  // asks the bus, unlocked
  bool Shares(const std::string& robot) const;  // mu_ held

  net::Bus* bus_;
  const ServerOptions options_;
  Counter count_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::pair<std::string, std::string>, std::deque<std::pair<std::shared_ptr<const core::Bytes>,
                                                                    std::vector<core::ChunkRef>>>> offered_;
  std::unordered_map<std::string, Slice> index_;
  std::map<std::string, Peer> peers_;
  std::map<std::string, Peer>::iterator next_peer_;  // round robin; sender thread
  std::vector<std::string> sharers_;  // ChunkSharers(), refreshed by the sender thread
  std::chrono::steady_clock::time_point sharers_at_{};
  std::unordered_map<std::string, SharedWrite> shared_;  // digest -> its latest shared write
  uint64_t bytes_served_ = 0;
  std::chrono::steady_clock::time_point last_activity_ = std::chrono::steady_clock::now();
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace rmx::sync
