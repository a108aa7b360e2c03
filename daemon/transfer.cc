#include "transfer.h"

namespace rmx::daemon {

Transfer::Transfer(const core::Config& config, store::Store* store, Stats* stats, Deliver deliver)
    : config_(config), store_(store), stats_(stats), deliver_(std::move(deliver)), min_bytes_(config.chunked_min_bytes) {}

Transfer::~Transfer() { Detach(); }

void Transfer::Attach(net::Bus* bus) {
  auto count = [stats = stats_](const std::string& name, uint64_t by) { stats->Inc(name, by); };
  sync::ServerOptions so;
  so.peer_budget_bytes_per_s = config_.peer_budget_bytes_per_s;
  auto server = std::make_unique<sync::ChunkServer>(bus, so, count);
  auto held = [store = store_](const std::string& owner, const std::string& learner, uint64_t version) {
    return store->MaxVersion(owner, learner) >= version;  // this version or a newer one is held
  };
  auto fetcher = std::make_unique<sync::ChunkFetcher>(bus, store_, sync::FetcherOptions{config_.robot_id}, held,
                                                      deliver_, count);
  std::lock_guard<std::mutex> lock(mu_);
  server_ = std::move(server);
  fetcher_ = std::move(fetcher);
}

void Transfer::Detach() {
  std::unique_ptr<sync::ChunkServer> server;
  std::unique_ptr<sync::ChunkFetcher> fetcher;
  {
    std::lock_guard<std::mutex> lock(mu_);
    server = std::move(server_);
    fetcher = std::move(fetcher_);
  }
  // Destroyed outside the lock: their threads may be inside a bus call.
}

Status Transfer::Offer(const core::WireModel& wire) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!server_) return Status::FailedPrecondition("not connected");
  return server_->Offer(wire);
}

void Transfer::OnManifest(net::ManifestMsg&& m) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fetcher_) fetcher_->OnManifest(std::move(m));
}

void Transfer::OnChunkRequest(net::ChunkRequestMsg&& r) {
  if (r.owner != config_.robot_id) return;  // asks another robot
  std::lock_guard<std::mutex> lock(mu_);
  if (server_) server_->OnRequest(std::move(r));
}

void Transfer::OnChunk(net::ChunkMsg&& c) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fetcher_) fetcher_->OnChunk(std::move(c));
}

}  // namespace rmx::daemon
