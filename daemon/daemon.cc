#include "daemon.h"

#include <spdlog/spdlog.h>

#include <cmath>

#include "core/cbor.h"
#include "sim_source.h"

namespace rmx::daemon {
namespace {

// Received models per intake batch (one store transaction): at most this many, and no more bytes than
// this unless one model alone is larger. Larger batches stop paying once the commit is a small part.
constexpr size_t kIntakeBatchModels = 64;
constexpr size_t kIntakeBatchBytes = size_t(32) << 20;
// Received memberships (certainties) per store transaction, at most.
constexpr size_t kCommitBatch = 256;

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// steady_clock is CLOCK_MONOTONIC on Linux: one clock for every process on the host.
int64_t MonotonicUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

Result<std::unique_ptr<Daemon>> Daemon::Create(const core::Config& config) {
  // Check every learner against the registry before anything is opened.
  learn::Registry registry;
  learn::RegisterBuiltinKinds(registry);
  for (size_t i = 0; i < config.learners.size(); i++) {
    const auto& l = config.learners[i];
    const std::string at = "learners[" + std::to_string(i) + "]";
    const learn::KindInfo* info = registry.Find(l.kind);
    if (!info) {
      std::string kinds;
      for (const auto& k : registry.Kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
      return Status::InvalidArgument(at + ".kind: unknown learner kind \"" + l.kind + "\" (known: " + kinds + ")");
    }
    auto opts = core::ResolveOptions(info->options, l.options);
    if (!opts.ok()) return Status::InvalidArgument(at + ".options: " + opts.status().message());
  }
  for (size_t i = 0; i < config.sources.size(); i++) {
    Status s = CheckSimSource(config, config.sources[i]);
    if (!s.ok()) return Status::InvalidArgument("sources[" + std::to_string(i) + "]." + s.message());
  }
  RMX_ASSIGN_OR_RETURN(std::unique_ptr<store::Store> store, store::Store::Open(config.store));
  RMX_ASSIGN_OR_RETURN(std::unique_ptr<Security> security, Security::Create(config, store.get()));
  std::unique_ptr<Daemon> d(new Daemon(config, std::move(store), std::move(security)));
  // Sensor-domain learners first: the others are fed their scores.
  for (const auto& l : config.learners)
    if (l.inputs_from.empty()) RMX_RETURN_IF_ERROR(d->host_.Add(l, config.domains.at(l.domain)));
  for (const auto& l : config.learners)
    if (!l.inputs_from.empty()) RMX_RETURN_IF_ERROR(d->host_.Add(l, {}));
  return d;
}

Daemon::Daemon(core::Config config, std::unique_ptr<store::Store> store, std::unique_ptr<Security> security)
    : config_(std::move(config)),
      store_(std::move(store)),
      security_(std::move(security)),
      host_(config_.robot_id, store_.get(), &registry_, &stats_),
      incarnation_(uint64_t(NowMs())) {
  learn::RegisterBuiltinKinds(registry_);
  host_.set_keep_versions(config_.keep_versions);
  learn_ = std::make_unique<Executor>("learn");
  control_ = std::make_unique<Executor>("control", Executor::Mode::kHeld);  // released by Start()
  // Checked memberships and certainties are stored a transaction per what was checked until the
  // commit runs.
  memberships_checked_ = std::make_unique<CommitQueue<store::ContextRecord>>(
      control_.get(), kCommitBatch, [this](std::vector<store::ContextRecord>&& r) { CommitMemberships(std::move(r)); });
  certainties_checked_ = std::make_unique<CommitQueue<store::CertaintyRecord>>(
      control_.get(), kCommitBatch, [this](std::vector<store::CertaintyRecord>&& r) { CommitCertainties(std::move(r)); });
  // Models that arrive whole are batched (one store transaction for what queued up); a reassembled
  // chunked one goes alone, so that Transfer::Verify sees its outcome.
  models_in_ = std::make_unique<ModelBatcher>(
      control_.get(), [this](std::vector<core::WireModel>&& batch) { IntakeModels(batch); }, kIntakeBatchModels,
      kIntakeBatchBytes);
  transfer_ = std::make_unique<Transfer>(config_, store_.get(), &stats_, [this](core::WireModel&& w) {
    std::vector<core::WireModel> one;
    one.push_back(std::move(w));
    control_->Post([this, one = std::move(one)]() mutable { transfer_->Verify(one[0], [&] { IntakeModels(one); }); });
  });
}

Daemon::~Daemon() { Shutdown(); }

Status Daemon::Start() {
  for (const auto& p : store_->Peers()) {
    PeerInfo info;
    info.robot_id = p.robot_id;
    info.software = p.software;
    info.incarnation = p.incarnation;
    info.first_seen_ms = p.first_seen_ms;
    info.last_change_ms = p.last_seen_ms;
    info.announce_body = p.announce_body;
    peers_.Restore(info);
  }
  host_.RestoreAll();
  // Everything a control task reads is wired before the bus can deliver; the control executor is
  // held until the end of Start() anyway, so a task queued by an early sample waits for all of it.
  RefreshLearnerViews();
  negotiator_ = std::make_unique<Negotiator>(
      &config_, store_.get(), &stats_, control_.get(), &registry_,
      Negotiator::Names{[this](const std::string& l) { return OwnFeatureSpace(l); },
                        [this](const std::string& p, const std::string& k) { return PeerFeatureSpace(p, k); }},
      [this](const net::MappingMsg& m) { return bus_->PublishMapping(m); },
      [this](const core::Mapping& m) {
        // A new agreement may make a peer's stored model mergeable.
        learn_->Post([this, peer = m.peer, kind = m.kind] { OfferLatest(peer, kind); });
      });
  net::BusOptions bo{config_.robot_id, config_.domain, config_.dds_config, config_.liveliness_lease_ms};
  bo.extra_xml = security_->DdsSecurityXml();
  bo.model_writer_optional = config_.security.dds;  // the permissions may forbid publishing models
  RMX_ASSIGN_OR_RETURN(bus_, net::Bus::Open(bo, this));
  if (!bus_->can_publish_models())
    spdlog::warn("this robot may not publish models (DDS permissions): {}", bus_->model_writer_error());
  transfer_->Attach(bus_.get());
  spdlog::info("robot {} on DDS domain {} (config: {}), store {}", config_.robot_id, config_.domain,
               bus_->config_source(), config_.store);
  Announce();
  if (auto held = security_->Held()) (void)bus_->PublishRevocation(*held);
  learn_->Post([this] {
    // Same version, same bytes as before the restart: republish, never re-version.
    for (const auto& name : host_.Names()) {
      auto latest = host_.Latest(name);
      if (latest.ok()) {
        Status s = Publish(*latest);
        if (s.ok()) spdlog::info("republished {}", core::ModelId(config_.robot_id, name, latest->version));
      }
    }
    RunSources();
  });
  control_->Release();
  return Status::Ok();
}

void Daemon::Shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  learn_->Stop();
  control_->Stop();
  negotiator_.reset();
  transfer_->Detach();
  if (bus_) {
    Status s = bus_->Leave(config_.robot_id);
    if (!s.ok()) spdlog::warn("leave: {}", s.ToString());
    bus_.reset();
  }
  store_.reset();
  spdlog::info("robot {} shut down", config_.robot_id);
}

void Daemon::Announce() {
  if (!bus_) return;
  core::Json learners = core::Json::array();
  for (const auto& name : host_.Names()) {
    const auto* c = host_.Config(name);
    // features: the raw dimensions it reads; feature_space: what its models consume (for q-reuse the
    // state variables and actions a peer's mapping may name).
    learners.push_back({{"name", name}, {"kind", c->kind}, {"domain", c->domain}, {"features", *host_.Inputs(name)},
                        {"feature_space", host_.FeatureSpace(name)}});
  }
  core::Json domains = core::Json::object();
  for (const auto& [d, dims] : config_.domains) domains[d] = dims;
  net::AnnounceMsg m{config_.robot_id, std::string("rmx ") + RMX_VERSION, net::kProtocolVersion, incarnation_,
                     core::ToCbor({{"domains", domains}, {"learners", learners}})};
  Status s = bus_->Announce(m);
  if (!s.ok()) spdlog::error("announce: {}", s.ToString());
}

void Daemon::RefreshLearnerViews() {
  std::map<std::string, std::vector<std::string>> fs;
  for (const auto& name : host_.Names()) fs[name] = host_.FeatureSpace(name);
  auto stats = host_.AllStats();
  std::lock_guard<std::mutex> lock(views_mu_);
  feature_spaces_ = std::move(fs);
  learner_stats_ = std::move(stats);
}

std::vector<std::string> Daemon::OwnFeatureSpace(const std::string& learner) const {
  std::lock_guard<std::mutex> lock(views_mu_);
  auto it = feature_spaces_.find(learner);
  return it == feature_spaces_.end() ? std::vector<std::string>{} : it->second;
}

std::vector<std::string> Daemon::PeerFeatureSpace(const std::string& peer, const std::string& kind) const {
  for (const auto& p : peers_.List()) {
    if (p.robot_id != peer) continue;
    auto body = core::FromCbor(p.announce_body);
    if (!body.ok() || !body->contains("learners") || !(*body)["learners"].is_array()) return {};
    for (const auto& l : (*body)["learners"]) {
      if (!l.is_object() || l.value("kind", "") != kind || !l.contains("feature_space")) continue;
      auto names = core::StringsField(l, "feature_space");
      return names.ok() ? *names : std::vector<std::string>{};
    }
  }
  return {};
}

Status Daemon::Publish(const core::WireModel& wire) {
  if (!bus_) return Status::FailedPrecondition("not connected");
  if (!bus_->can_publish_models()) {
    stats_.Inc("publish_forbidden");
    return Status::FailedPrecondition("this robot may not publish models: " + bus_->model_writer_error());
  }
  const core::WireModel signed_wire = security_->Sign(wire);
  Status s = transfer_->Chunked(signed_wire) ? transfer_->Offer(signed_wire) : bus_->PublishModel(signed_wire);
  if (!s.ok()) {
    stats_.Inc("publish_failed");
    spdlog::error("publish {}: {}", core::ModelId(wire.owner, wire.learner, wire.version), s.ToString());
    return s;
  }
  stats_.Inc("models_published");
  return s;
}

void Daemon::RunSources() {
  for (const auto& src : config_.sources) {
    if (store_->DatasetSize(src.learner) > 0) continue;  // generated before a restart: keep it
    auto batch = GenerateSimBatch(config_, src);
    if (!batch.ok()) {
      spdlog::error("source for {}: {}", src.learner, batch.status().ToString());
      continue;
    }
    auto stored = host_.Ingest(src.learner, *batch);
    if (!stored.ok()) {
      spdlog::error("source for {}: {}", src.learner, stored.status().ToString());
      continue;
    }
    spdlog::info("source {} for {}: {} labelled instances", src.profile, src.learner, *stored);
  }
  if (!config_.train_auto) return;
  for (const auto& name : host_.Names())
    if (host_.HasUntrainedData(name)) TrainAndPublish(name);
}

void Daemon::TrainAndPublish(const std::string& name) {
  auto out = host_.Train(name);
  RefreshLearnerViews();
  if (!out.ok()) {
    spdlog::error("train {}: {}", name, out.status().ToString());
    return;
  }
  spdlog::info("trained {} on {} instances in {:.3f} s ({} bytes)", core::ModelId(config_.robot_id, name, out->model.version),
               out->instances, out->seconds, out->model.ByteSize());
  if (config_.publish_on_train) (void)Publish(out->model);
}

// ---- bus callbacks: hand over to the control executor ------------------------------------------

void Daemon::OnAnnounce(net::AnnounceMsg&& m) {
  control_->Post([this, m = std::move(m)] {
    if (security_->IsRevoked(m.robot_id)) return stats_.Inc("announces_dropped/revoked");
    if (m.robot_id == config_.robot_id) {
      stats_.Inc("announce_duplicate_robot_id");
      spdlog::error("another process announces our robot id {}: robot ids must be unique", m.robot_id);
      return;
    }
    const int64_t now = NowMs();
    if (peers_.Alive(m.robot_id, m.software, m.protocol, m.incarnation, m.body, now)) {
      spdlog::info("peer {} is alive ({})", m.robot_id, m.software);
      Status s = store_->PutPeer({m.robot_id, m.software, m.incarnation, now, now, m.body});
      if (!s.ok()) spdlog::error("store peer {}: {}", m.robot_id, s.ToString());
    }
    stats_.Inc("announces_received");
  });
}

void Daemon::OnPeerGone(const std::string& robot_id, bool clean) {
  control_->Post([this, robot_id, clean] {
    const int64_t now = NowMs();
    if (!peers_.Gone(robot_id, clean, now)) return;
    spdlog::info("peer {} {}", robot_id, clean ? "left" : "lost (liveliness lease expired)");
    for (const auto& p : peers_.List())
      if (p.robot_id == robot_id)
        (void)store_->PutPeer({p.robot_id, p.software, p.incarnation, p.first_seen_ms, now, p.announce_body});
  });
}

void Daemon::OnModel(core::WireModel&& m) {
  if (models_in_->Push(std::move(m))) return;
  stats_.Inc("models_dropped");
  stats_.Inc("models_dropped/shutting_down");
}

void Daemon::OnMembership(net::MembershipMsg&& m) {
  last_membership_taken_us_ = MonotonicUs();
  // Checked in arrival order among the control executor's tasks (after the announce that made its
  // robot a peer, before a later departure); stored in the next commit.
  control_->Post([this, m = std::move(m)]() mutable { CheckMembership(m); });
}

void Daemon::CheckMembership(net::MembershipMsg& m) {
  auto drop = [&](const std::string& reason) {
    stats_.Inc("memberships_dropped");
    stats_.Inc("memberships_dropped/" + reason);
    spdlog::debug("dropped membership {}/{}: {}", m.robot_id, m.context_id, reason);
  };
  if (security_->IsRevoked(m.robot_id)) return drop("revoked");
  if (!peers_.IsAlive(m.robot_id)) return drop("unknown_peer");
  auto body = core::FromCbor(m.body);
  auto names = body.ok() ? core::StringsField(*body, "names") : Result<std::vector<std::string>>(body.status());
  if (!names.ok() || names->size() != m.values.size() || names->empty() || m.context_id.empty())
    return drop("malformed");
  for (double v : m.values)
    if (!std::isnan(v) && !(v >= 0.0 && v <= 1.0)) return drop("out_of_range");
  memberships_checked_->Add({m.robot_id, m.context_id, int64_t(m.stamp_ms), std::move(names).value(), std::move(m.values)});
}

size_t Daemon::CountCommitted(const std::string& what, const std::vector<Status>& results,
                              const std::function<std::string(size_t)>& id) {
  size_t stored = 0;
  for (size_t i = 0; i < results.size(); i++) {
    if (results[i].ok()) {
      stored++;
      continue;
    }
    spdlog::warn("store {} {}: {}", what, id(i), results[i].ToString());
    stats_.Inc(what + "_dropped");
    stats_.Inc(what + "_dropped/store");
  }
  if (stored) stats_.Inc(what + "_received", stored);
  return stored;
}

void Daemon::CommitMemberships(std::vector<store::ContextRecord>&& records) {
  std::vector<Status> results;
  (void)store_->PutContexts(records, config_.context_keep, &results);  // a failed transaction sets every result
  if (CountCommitted("memberships", results, [&](size_t i) { return records[i].robot + "/" + records[i].context_id; }))
    last_membership_stored_us_ = MonotonicUs();
}

void Daemon::OnCertainty(net::CertaintyMsg&& m) {
  control_->Post([this, m = std::move(m)] { CheckCertainty(m); });
}

void Daemon::CheckCertainty(const net::CertaintyMsg& m) {
  auto drop = [&](const std::string& reason) {
    stats_.Inc("certainties_dropped");
    stats_.Inc("certainties_dropped/" + reason);
    spdlog::debug("dropped certainty {}/{}/{}: {}", m.robot_id, m.learner, m.context_id, reason);
  };
  if (m.robot_id == config_.robot_id) return;  // our own, already stored when published
  if (security_->IsRevoked(m.robot_id)) return drop("revoked");
  if (!peers_.IsAlive(m.robot_id)) return drop("unknown_peer");
  if (m.context_id.empty() || m.learner.empty()) return drop("malformed");
  if (!std::isfinite(m.prediction) || !std::isfinite(m.certainty)) return drop("not_finite");
  certainties_checked_->Add({m.robot_id, m.learner, m.context_id, NowMs(), m.prediction, m.certainty});
}

void Daemon::CommitCertainties(std::vector<store::CertaintyRecord>&& records) {
  std::vector<Status> results;
  (void)store_->PutCertainties(records, config_.context_keep, &results);  // a failed transaction sets every result
  CountCommitted("certainties", results,
                 [&](size_t i) { return records[i].robot + "/" + records[i].learner + "/" + records[i].context_id; });
}

void Daemon::OnLabel(net::LabelMsg&& m) {
  control_->Post([this, m = std::move(m)] { IntakeLabel(m); });
}

void Daemon::OnMapping(net::MappingMsg&& m) {
  control_->Post([this, m = std::move(m)] {
    const std::string& other = m.proposer == config_.robot_id ? m.responder : m.proposer;
    if (m.proposer != config_.robot_id && m.responder != config_.robot_id) return;  // not ours
    if (security_->IsRevoked(other)) return stats_.Inc("mapping_messages_dropped/revoked");
    if (!peers_.IsAlive(other)) {
      stats_.Inc("mapping_messages_dropped/unknown_peer");
      return;
    }
    stats_.Inc("mapping_messages_received");
    if (negotiator_) negotiator_->OnMessage(m);
  });
}

void Daemon::OfferLatest(const std::string& peer, const std::string& kind) {
  if (config_.merge_policy != "auto") return;  // merge policy off: received models are only stored
  if (security_->IsRevoked(peer)) return;  // what it sent before its revocation stays unmerged
  for (const auto& stored : store_->LatestModels(peer)) {
    if (stored.wire.kind != kind) continue;
    auto model = core::Open(stored.wire);
    if (model.ok()) MergeReceived(*model);
  }
}

void Daemon::OnManifest(net::ManifestMsg&& m) {
  // Signature and revocation before a single chunk is asked for (the signature covers the header
  // and the checksum, which the manifest carries; the reassembled model is checked again at intake).
  core::WireModel header{m.owner, m.learner, m.kind, m.version, m.schema, m.checksum, {}, {}, m.signature};
  std::string detail;
  if (const std::string reason = security_->CheckModel(header, &detail); !reason.empty()) {
    stats_.Inc("manifests_dropped/" + reason);
    spdlog::warn("dropped manifest {}: {}: {}", core::ModelId(m.owner, m.learner, m.version), reason, detail);
    return;
  }
  transfer_->OnManifest(std::move(m));
}

void Daemon::OnChunkRequest(net::ChunkRequestMsg&& r) {
  if (security_->IsRevoked(r.requester)) return stats_.Inc("chunk_requests_dropped/revoked");
  transfer_->OnChunkRequest(std::move(r));
}

void Daemon::OnRevocation(net::RevocationMsg&& m) {
  control_->Post([this, m = std::move(m)] {
    auto adopted = security_->Receive(m);
    if (!adopted.ok()) {
      stats_.Inc("revocations_dropped");
      spdlog::warn("dropped revocation list {} from {}: {}", m.serial, m.issuer, adopted.status().ToString());
      return;
    }
    if (!*adopted) return;  // not newer than the one held
    stats_.Inc("revocations_adopted");
    // Pass it on (robots that were away get it from us), and stop treating revoked peers as alive.
    if (auto held = security_->Held(); held && bus_) (void)bus_->PublishRevocation(*held);
    const int64_t now = NowMs();
    for (const auto& p : peers_.List())
      if (p.alive && security_->IsRevoked(p.robot_id) && peers_.Gone(p.robot_id, false, now))
        spdlog::warn("peer {} is revoked: ignored from now on", p.robot_id);
  });
}

void Daemon::OnCommand(net::CommandMsg&& m) {
  if (!m.target.empty() && m.target != config_.robot_id) return;
  control_->Post([this, m = std::move(m)] { HandleCommand(m); });
}

void Daemon::MergeReceived(const core::Model& peer) {
  std::map<std::string, core::Mapping> mappings;
  if (auto m = store_->LatestMapping(peer.owner, peer.kind); m.ok()) mappings[peer.kind] = *m;
  const auto outcomes = host_.Merge(peer, mappings);
  RefreshLearnerViews();
  for (const auto& out : outcomes) {
    const std::string status = out.changed ? "merged into " + core::ModelId(config_.robot_id, out.learner, out.model.version)
                                           : out.summary;
    (void)store_->SetModelStatus(peer.owner, peer.learner, peer.version, status);
    spdlog::info("merge {} -> {}: {}", core::ModelId(peer.owner, peer.learner, peer.version), out.learner, status);
    if (out.changed) (void)Publish(out.model);
  }
}

}  // namespace rmx::daemon
