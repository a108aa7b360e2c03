#include "sync/chunk_server.h"

#include <algorithm>
#include <spdlog/spdlog.h>

namespace rmx::sync {

using Clock = std::chrono::steady_clock;

namespace {
int64_t WallMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

ChunkServer::ChunkServer(net::Bus* bus, ServerOptions options, Counter count)
    : bus_(bus), options_(options), count_(std::move(count)) {
  thread_ = std::thread([this] { Run(); });
}

ChunkServer::~ChunkServer() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

Status ChunkServer::Offer(const core::WireModel& wire) {
  auto payload = std::make_shared<const core::Bytes>(wire.payload);
  std::vector<core::ChunkRef> chunks = core::SplitContent(*payload, options_.params);
  net::ManifestMsg m{wire.owner, wire.learner, wire.kind, wire.version, wire.schema, wire.checksum, wire.meta,
                     uint64_t(payload->size()), {}, {}, wire.signature};
  for (const auto& c : chunks) {
    m.digests.push_back(c.digest);
    m.sizes.push_back(uint32_t(c.size));
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto& versions = offered_[{wire.owner, wire.learner}];
    versions.emplace_back(payload, std::move(chunks));
    while (versions.size() > std::max<size_t>(1, options_.keep_versions)) versions.pop_front();
    Reindex();
    last_activity_ = Clock::now();  // idle time counts from the offer, not from the (slow) split
  }
  return bus_->PublishManifest(m);
}

void ChunkServer::Reindex() {
  index_.clear();
  for (const auto& [key, versions] : offered_)
    for (const auto& [payload, chunks] : versions)
      for (const auto& c : chunks) index_[c.digest] = {payload, c.offset, c.size};
}

void ChunkServer::OnRequest(net::ChunkRequestMsg&& r) {
  std::lock_guard<std::mutex> lock(mu_);
  last_activity_ = Clock::now();
  Peer& p = peers_[r.requester];
  p.model = core::ModelId(r.owner, r.learner, r.version);
  p.last_request_ms = WallMs();
  for (auto& d : r.digests) {
    if (!index_.count(d)) {
      count_("chunks_unknown_requested", 1);
      continue;
    }
    if (p.queued.insert(d).second) p.queue.push_back(std::move(d));
  }
  cv_.notify_all();
}

uint64_t ChunkServer::bytes_served() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_served_;
}

std::vector<ServedRow> ChunkServer::Served() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ServedRow> rows;
  for (const auto& [id, p] : peers_) {
    ServedRow r{id, p.model, p.chunks_sent, p.bytes_sent, uint64_t(p.queue.size()), 0, p.last_request_ms, p.last_sent_ms};
    for (const auto& d : p.queue)
      if (auto it = index_.find(d); it != index_.end()) r.bytes_queued += it->second.size;
    rows.push_back(std::move(r));
  }
  std::stable_sort(rows.begin(), rows.end(), [](const ServedRow& a, const ServedRow& b) {
    return std::max(a.last_request_ms, a.last_sent_ms) > std::max(b.last_request_ms, b.last_sent_ms);
  });
  return rows;
}

int64_t ChunkServer::IdleMs() const {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [id, p] : peers_)
    if (!p.queue.empty()) return 0;
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - last_activity_).count();
}

void ChunkServer::Run() {
  std::unique_lock<std::mutex> lock(mu_);
  auto next_peer = peers_.begin();
  for (;;) {
    if (stop_) return;
    // Round robin over requesters with work and budget; otherwise sleep until one has either.
    const double budget = double(options_.peer_budget_bytes_per_s);
    Clock::duration wait = std::chrono::seconds(1);
    std::string requester, digest;
    Slice slice;
    for (auto& [id, p] : peers_)  // drop what is no longer offered
      while (!p.queue.empty() && !index_.count(p.queue.front())) p.queued.erase(p.queue.front()), p.queue.pop_front();
    for (size_t tried = 0; tried < peers_.size() && requester.empty(); tried++) {
      if (next_peer == peers_.end()) next_peer = peers_.begin();
      Peer& p = next_peer->second;
      const std::string& id = next_peer->first;
      ++next_peer;
      if (p.queue.empty()) continue;
      auto it = index_.find(p.queue.front());
      if (budget > 0) {
        const auto now = Clock::now();
        // Burst of at most one second's budget (and at least one chunk).
        p.tokens = std::min(std::max(budget, double(it->second.size)),
                            p.tokens + budget * std::chrono::duration<double>(now - p.refilled).count());
        p.refilled = now;
        if (p.tokens < double(it->second.size)) {
          wait = std::min(wait, std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>((double(it->second.size) - p.tokens) / budget)));
          continue;
        }
        p.tokens -= double(it->second.size);
      }
      requester = id;
      digest = p.queue.front();
      slice = it->second;
      p.queued.erase(digest);
      p.queue.pop_front();
    }
    if (requester.empty()) {
      cv_.wait_for(lock, wait);
      continue;
    }
    lock.unlock();
    net::ChunkMsg c{requester, digest,
                    core::Bytes(slice.payload->begin() + long(slice.offset),
                                slice.payload->begin() + long(slice.offset + slice.size))};
    Status s = bus_->SendChunk(c);
    lock.lock();
    last_activity_ = Clock::now();
    if (!s.ok()) {
      spdlog::warn("send chunk {} to {}: {}", digest, requester, s.ToString());
      count_("chunks_send_failed", 1);
      continue;  // the requester asks again when it sees no progress
    }
    bytes_served_ += slice.size;
    if (auto it = peers_.find(requester); it != peers_.end()) {
      it->second.chunks_sent++;
      it->second.bytes_sent += slice.size;
      it->second.last_sent_ms = WallMs();
    }
    count_("chunks_sent", 1);
    count_("chunk_bytes_sent", slice.size);
  }
}

}  // namespace rmx::sync
