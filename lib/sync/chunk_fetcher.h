// The receiving side of chunked model transfer: for each manifest it asks the owner only for the
// chunks the store lacks (from an earlier version or an interrupted transfer), verifies and persists
// each chunk as it arrives (so a transfer resumes after either side restarts), re-asks when no chunk
// came for a while, and hands the reassembled envelope to `deliver`, which verifies it like any model.
// Chunks written on rmx/SharedChunk (once for every robot that asked) are taken by whichever pending
// transfer lacks them; one that no transfer wants yet is kept a short while, for a manifest that has
// not been handled yet (its robot asked for the chunk before this one's manifest came).
// Chunks unused for options.chunk_retention_ms are deleted from the store by the same worker.
// One worker thread; the On* calls only queue. Thread-safe.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "core/model.h"
#include "net/bus.h"
#include "store/store.h"
#include "sync/chunk_server.h"
#include "sync/transfer_book.h"

namespace rmx::sync {

struct FetcherOptions {
  std::string robot_id;
  int retry_ms = 1000;                       // re-ask for missing chunks after this long without one
  uint64_t max_payload_bytes = uint64_t(1) << 30;  // larger manifests are dropped
  // With a TransferBook: false = a transfer is done once `deliver` returns; true = whoever `deliver`
  // hands the envelope to verifies it later and reports Done/Failed to the book itself.
  bool deliver_reports_outcome = false;
  // Chunks are kept so that the next version of a model fetches only what changed, and an
  // interrupted transfer resumes. One not used (stored, or reused by a manifest) for this long is
  // deleted, unless a pending transfer needs it; 0 keeps every chunk.
  int64_t chunk_retention_ms = 0;
  int64_t prune_every_ms = 10 * 60 * 1000;  // how often the worker looks for such chunks
  // Shared chunks no transfer wants are kept this long, up to unclaimed_bytes in all (the oldest go
  // first), for a manifest still on its way; see ServerOptions::shared_repeat_ms.
  int unclaimed_ms = 2000;
  uint64_t unclaimed_bytes = uint64_t(32) << 20;
};

class ChunkFetcher {
 public:
  // True when (owner, learner, version) is already stored: its manifest is ignored.
  using Held = std::function<bool(const std::string& owner, const std::string& learner, uint64_t version)>;
  using Deliver = std::function<void(core::WireModel&& wire)>;
  // `bus`, `store` and `book` (optional: progress accounting) must outlive the fetcher.
  ChunkFetcher(net::Bus* bus, store::Store* store, FetcherOptions options, Held held, Deliver deliver, Counter count,
               TransferBook* book = nullptr);
  ~ChunkFetcher();
  ChunkFetcher(const ChunkFetcher&) = delete;
  ChunkFetcher& operator=(const ChunkFetcher&) = delete;

  void OnManifest(net::ManifestMsg&& m);
  void OnChunk(net::ChunkMsg&& c);

  // Transfers waiting for chunks (for tests and stats).
  size_t Pending() const;

 private:
  struct Transfer {
    net::ManifestMsg manifest;
    std::set<std::string> missing;
    std::map<std::string, uint64_t> positions;  // digest -> how often it occurs in the payload
    std::set<std::string> received;  // arrived during this transfer, checked against their digests
    uint64_t bytes_held = 0, chunks_held = 0;   // counted per position
    std::chrono::steady_clock::time_point last_progress;
  };
  using Key = std::pair<std::string, std::string>;  // owner, learner
  void Run();
  void HandleManifest(net::ManifestMsg&& m);
  void HandleChunks(std::vector<net::ChunkMsg>&& chunks);
  void Request(const Transfer& t);
  void KeepUnclaimed(net::ChunkMsg&& c);
  void ExpireUnclaimed();
  std::vector<net::ChunkMsg> Claim(const std::set<std::string>& missing);
  void Complete(Transfer&& t);
  void PruneChunks();

  net::Bus* bus_;
  store::Store* store_;
  const FetcherOptions options_;
  Held held_;
  Deliver deliver_;
  Counter count_;
  TransferBook* book_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::variant<net::ManifestMsg, net::ChunkMsg>> queue_;
  bool stop_ = false;
  std::map<Key, Transfer> pending_;  // worker thread only (size read under mu_)
  std::chrono::steady_clock::time_point next_prune_{};  // worker thread only
  struct Unclaimed {
    net::ChunkMsg chunk;
    std::chrono::steady_clock::time_point at;
  };
  std::deque<Unclaimed> unclaimed_;  // worker thread only, oldest first
  uint64_t unclaimed_bytes_ = 0;
  size_t pending_count_ = 0;
  std::thread thread_;
};

}  // namespace rmx::sync
