#include "negotiator.h"

#include <spdlog/spdlog.h>

#include "core/cbor.h"

namespace rmx::daemon {
namespace {

using core::Json;
using Clock = std::chrono::steady_clock;

std::map<std::string, std::string> Reverse(const std::map<std::string, std::string>& m) {
  std::map<std::string, std::string> r;
  for (const auto& [a, b] : m) r[b] = a;
  return r;
}

std::string Describe(const std::map<std::string, std::string>& pairs) {
  std::string s;
  for (const auto& [a, b] : pairs) s += (s.empty() ? "" : ", ") + a + "=" + b;
  return s;
}

}  // namespace

Negotiator::Negotiator(const core::Config* config, store::Store* store, Stats* stats, Executor* control,
                       const learn::Registry* registry, Names names, Publish publish,
                       std::function<void(const core::Mapping&)> on_agreed)
    : config_(config), store_(store), registry_(registry), names_(std::move(names)), stats_(stats), control_(control),
      publish_(std::move(publish)), on_agreed_(std::move(on_agreed)), timer_([this] { ExpireLoop(); }) {}

learn::MappingMethod Negotiator::MethodOf(const std::string& kind) const {
  const learn::KindInfo* info = registry_->Find(kind);
  return info ? info->mapping : learn::MappingMethod::kNone;
}

const core::LearnerConfig* Negotiator::OwnLearner(const std::string& kind) const {
  for (const auto& l : config_->learners)
    if (l.kind == kind) return &l;
  return nullptr;
}

Result<KappaEvidence> Negotiator::KappaEvidenceWith(const std::string& peer, const std::string& kind) const {
  const core::LearnerConfig* own = OwnLearner(kind);
  if (!own) return Status::FailedPrecondition("this robot has no " + kind + " learner");
  return PairCertainties(store_->Certainties(config_->robot_id), own->name, store_->Certainties(peer));
}

Result<core::Mapping> Negotiator::ProposeOther(const std::string& peer, const std::string& kind, uint64_t version) const {
  const core::LearnerConfig* own = OwnLearner(kind);
  if (!own) return Status::FailedPrecondition("this robot has no " + kind + " learner");
  if (MethodOf(kind) == learn::MappingMethod::kKappa) {
    RMX_ASSIGN_OR_RETURN(KappaEvidence e, KappaEvidenceWith(peer, kind));
    const learn::KindInfo* info = registry_->Find(kind);
    RMX_ASSIGN_OR_RETURN(core::Options opts, core::ResolveOptions(info->options, own->options));
    return KappaProposal(peer, kind, version, e, opts.GetNumber("theta"), uint64_t(config_->mapping_min_pairs));
  }
  const auto peer_names = names_.peer(peer, kind);
  if (peer_names.empty()) return Status::FailedPrecondition(peer + " declares no " + kind + " learner");
  return NamesProposal(peer, kind, version, names_.own(own->name), peer_names, own->correspondence);
}

Result<core::Mapping> Negotiator::AnswerOther(const std::string& peer, const std::string& kind, uint64_t version,
                                              const Json& body) const {
  const core::LearnerConfig* own = OwnLearner(kind);
  if (!own) return Status::FailedPrecondition("this robot has no " + kind + " learner");
  if (MethodOf(kind) == learn::MappingMethod::kKappa) {
    RMX_ASSIGN_OR_RETURN(KappaEvidence e, KappaEvidenceWith(peer, kind));
    return KappaAnswer(peer, kind, version, body, e, uint64_t(config_->mapping_min_pairs));
  }
  return NamesAnswer(peer, kind, version, body, names_.own(own->name), names_.peer(peer, kind));
}

Negotiator::~Negotiator() {
  {
    std::lock_guard<std::mutex> lock(timer_mu_);
    stopping_ = true;
  }
  timer_cv_.notify_all();
  timer_.join();
}

Result<transfer::PairedMemberships> Negotiator::Evidence(const std::string& peer) const {
  const auto own = store_->Contexts(config_->robot_id);
  const auto theirs = store_->Contexts(peer);
  std::map<std::string, const store::ContextRecord*> by_id;
  for (const auto& c : theirs) by_id[c.context_id] = &c;
  transfer::PairedMemberships e;
  std::vector<std::pair<const store::ContextRecord*, const store::ContextRecord*>> pairs;
  for (const auto& c : own) {
    auto it = by_id.find(c.context_id);
    if (it == by_id.end()) continue;
    // Both robots' property sets may change when they retrain: pair only observations made with the
    // names of the latest ones.
    pairs.emplace_back(&c, it->second);
  }
  if (!pairs.empty()) {
    e.own_names = pairs.back().first->names;
    e.peer_names = pairs.back().second->names;
  }
  std::vector<std::pair<const store::ContextRecord*, const store::ContextRecord*>> usable;
  for (const auto& p : pairs)
    if (p.first->names == e.own_names && p.second->names == e.peer_names) usable.push_back(p);
  e.own.resize(long(usable.size()), long(e.own_names.size()));
  e.peer.resize(long(usable.size()), long(e.peer_names.size()));
  for (size_t i = 0; i < usable.size(); i++) {
    for (size_t j = 0; j < e.own_names.size(); j++) e.own(long(i), long(j)) = usable[i].first->values[j];
    for (size_t k = 0; k < e.peer_names.size(); k++) e.peer(long(i), long(k)) = usable[i].second->values[k];
    e.context_ids.push_back(usable[i].first->context_id);
  }
  if (long(usable.size()) < config_->mapping_min_pairs)
    return Status::FailedPrecondition("no shared evidence with " + peer + ": " + std::to_string(usable.size()) +
                                      " paired observations (need " + std::to_string(config_->mapping_min_pairs) +
                                      "; both robots must observe the same context ids)");
  return e;
}

Result<transfer::PropertyMapping> Negotiator::Compute(const std::string& peer, const std::string& kind) const {
  if (MethodOf(kind) != learn::MappingMethod::kProperties)
    return Status::Unsupported("learner kind '" + kind + "' has no property mapping");
  RMX_ASSIGN_OR_RETURN(transfer::PairedMemberships e, Evidence(peer));
  transfer::SelectionOptions o;
  o.threshold = config_->mapping_threshold;
  o.mutual = config_->mapping_mutual;
  return transfer::MapProperties(e, o, config_->mapping_min_pairs);
}

void Negotiator::Propose(const std::string& peer, const std::string& kind, Done done) {
  const Key key{peer, kind};
  if (proposing_.count(key)) return done(Status::FailedPrecondition("a negotiation with " + peer + " for " + kind + " is already running"));
  const learn::MappingMethod method = MethodOf(kind);
  if (method == learn::MappingMethod::kNone)
    return done(Status::Unsupported("learner kind '" + kind + "' merges without a negotiated mapping"));
  if (method != learn::MappingMethod::kProperties) {
    auto agreed = store_->LatestMapping(peer, kind);
    const uint64_t version = (agreed.ok() ? agreed->version : 0) + 1;
    auto mine = ProposeOther(peer, kind, version);
    if (!mine.ok()) return done(mine.status());
    Pending p;
    p.version = version;
    p.mine = *mine;
    p.deadline = Clock::now() + std::chrono::milliseconds(config_->negotiation_timeout_ms);
    p.done = std::move(done);
    Json body = method == learn::MappingMethod::kKappa ? KappaBody(*mine) : NamesBody(*mine);
    spdlog::info("mapping {}@{} with {}: proposed {}", kind, version, peer, body.dump());
    SendBody(config_->robot_id, peer, kind, version, net::MappingState::kPropose, std::move(body));
    stats_->Inc("mappings_proposed");
    {
      std::lock_guard<std::mutex> lock(timer_mu_);
      if (!next_deadline_ || p.deadline < *next_deadline_) next_deadline_ = p.deadline;
    }
    timer_cv_.notify_all();
    proposing_[key] = std::move(p);
    return;
  }
  auto mapping = Compute(peer, kind);
  if (!mapping.ok()) return done(mapping.status());
  auto agreed = store_->LatestMapping(peer, kind);
  Pending p;
  p.version = (agreed.ok() ? agreed->version : 0) + 1;
  p.own_to_peer = mapping->own_to_peer;
  p.evidence = std::move(mapping).value();
  p.deadline = Clock::now() + std::chrono::milliseconds(config_->negotiation_timeout_ms);
  p.done = std::move(done);
  Send(config_->robot_id, peer, kind, p.version, net::MappingState::kPropose, p.own_to_peer, &p.evidence, "");
  spdlog::info("mapping {}@{} with {}: proposed {}", kind, p.version, peer, Describe(p.own_to_peer));
  stats_->Inc("mappings_proposed");
  {
    std::lock_guard<std::mutex> lock(timer_mu_);
    if (!next_deadline_ || p.deadline < *next_deadline_) next_deadline_ = p.deadline;
  }
  timer_cv_.notify_all();
  proposing_[key] = std::move(p);
}

void Negotiator::OnMessage(const net::MappingMsg& m) {
  if (m.proposer == config_->robot_id) return OnAnswer(m);
  if (m.responder == config_->robot_id && m.state == net::MappingState::kPropose) {
    const learn::MappingMethod method = MethodOf(m.learner_kind);
    if (method == learn::MappingMethod::kKappa || method == learn::MappingMethod::kNames) return OnOtherProposal(m);
    return OnProposal(m);
  }
  if (m.responder == config_->robot_id && m.state == net::MappingState::kReject) {
    // The proposer withdrew (it gave up waiting): forget a counter-proposal of ours to it.
    auto it = countering_.find({m.proposer, m.learner_kind});
    if (it != countering_.end() && it->second.version == m.version) countering_.erase(it);
    return;
  }
  if (m.responder == config_->robot_id && m.state == net::MappingState::kAccept) {
    // The proposer accepted our counter-proposal.
    auto it = countering_.find({m.proposer, m.learner_kind});
    if (it == countering_.end() || it->second.version != m.version) return;
    if (Store(m.proposer, m.learner_kind, m.version, it->second.own_to_peer, it->second.evidence).ok())
      spdlog::info("mapping {}@{} with {}: agreed (our counter-proposal)", m.learner_kind, m.version, m.proposer);
    countering_.erase(it);
  }
}

void Negotiator::OnProposal(const net::MappingMsg& m) {
  const std::string& peer = m.proposer;
  auto reject = [&](const std::string& reason) {
    stats_->Inc("mappings_rejected");
    spdlog::warn("mapping {}@{} from {}: rejected: {}", m.learner_kind, m.version, peer, reason);
    Send(peer, config_->robot_id, m.learner_kind, m.version, net::MappingState::kReject, {}, nullptr, reason);
  };
  auto body = core::FromCbor(m.body);
  if (!body.ok() || !body->contains("pairs") || !(*body)["pairs"].is_object()) return reject("undecodable proposal");
  std::map<std::string, std::string> proposed;  // proposer's name -> ours
  for (const auto& [k, v] : (*body)["pairs"].items()) {
    if (!v.is_string()) return reject("undecodable proposal");
    proposed[k] = v.get<std::string>();
  }
  auto agreed = store_->LatestMapping(peer, m.learner_kind);
  if (agreed.ok() && agreed->version == m.version && agreed->pairs == proposed) {
    // We agreed this very proposal already and the proposer did not hear it (our accept was lost, or
    // it had given up): accept again, so both sides end up holding the same version.
    Send(peer, config_->robot_id, m.learner_kind, m.version, net::MappingState::kAccept, proposed, nullptr, "");
    stats_->Inc("mappings_reaccepted");
    spdlog::info("mapping {}@{} from {}: accepted again (already agreed)", m.learner_kind, m.version, peer);
    return;
  }
  if (agreed.ok() && agreed->version >= m.version)
    return reject("stale version " + std::to_string(m.version) + " (agreed " + std::to_string(agreed->version) + ")");
  auto mine = Compute(peer, m.learner_kind);
  if (!mine.ok()) return reject(mine.status().message());
  // Names the proposal uses must exist on both sides, as our evidence knows them.
  transfer::PairedMemberships e = *Evidence(peer);
  std::string unknown;
  for (const auto& [theirs, ours] : proposed) {
    if (std::find(e.peer_names.begin(), e.peer_names.end(), theirs) == e.peer_names.end()) unknown += " " + theirs;
    if (std::find(e.own_names.begin(), e.own_names.end(), ours) == e.own_names.end()) unknown += " " + ours;
  }
  if (!unknown.empty()) return reject("names properties that are not in the shared evidence:" + unknown);
  const auto my_view = Reverse(mine->own_to_peer);  // theirs -> ours, as our evidence sees it
  if (my_view == proposed) {
    if (!Store(peer, m.learner_kind, m.version, mine->own_to_peer, *mine).ok()) return reject("cannot store the mapping");
    Send(peer, config_->robot_id, m.learner_kind, m.version, net::MappingState::kAccept, proposed, &*mine, "");
    spdlog::info("mapping {}@{} from {}: accepted {}", m.learner_kind, m.version, peer, Describe(proposed));
    return;
  }
  std::map<std::string, std::string> both;  // theirs -> ours, supported by both matrices
  for (const auto& [theirs, ours] : proposed)
    if (auto it = my_view.find(theirs); it != my_view.end() && it->second == ours) both[theirs] = ours;
  if (both.empty()) return reject("our evidence supports none of the proposed pairs");
  Pending p;
  p.version = m.version;
  p.own_to_peer = Reverse(both);
  p.evidence = std::move(mine).value();
  countering_[{peer, m.learner_kind}] = std::move(p);
  stats_->Inc("mappings_countered");
  Send(peer, config_->robot_id, m.learner_kind, m.version, net::MappingState::kCounter, both, nullptr,
       "our evidence supports " + std::to_string(both.size()) + " of the " + std::to_string(proposed.size()) + " pairs");
  spdlog::info("mapping {}@{} from {}: countered with {}", m.learner_kind, m.version, peer, Describe(both));
}

void Negotiator::OnOtherProposal(const net::MappingMsg& m) {
  const std::string& peer = m.proposer;
  auto reject = [&](const std::string& reason) {
    stats_->Inc("mappings_rejected");
    spdlog::warn("mapping {}@{} from {}: rejected: {}", m.learner_kind, m.version, peer, reason);
    SendBody(peer, config_->robot_id, m.learner_kind, m.version, net::MappingState::kReject, {{"reason", reason}});
  };
  auto body = core::FromCbor(m.body);
  if (!body.ok()) return reject("undecodable proposal");
  auto agreed = store_->LatestMapping(peer, m.learner_kind);
  if (agreed.ok() && agreed->version >= m.version)
    return reject("stale version " + std::to_string(m.version) + " (agreed " + std::to_string(agreed->version) + ")");
  auto mine = AnswerOther(peer, m.learner_kind, m.version, *body);
  if (!mine.ok()) return reject(mine.status().message());
  if (!StoreMapping(*mine).ok()) return reject("cannot store the mapping");
  SendBody(peer, config_->robot_id, m.learner_kind, m.version, net::MappingState::kAccept, *body);
  spdlog::info("mapping {}@{} from {}: accepted {}", m.learner_kind, m.version, peer, body->dump());
}

void Negotiator::SendBody(const std::string& proposer, const std::string& responder, const std::string& kind,
                          uint64_t version, net::MappingState state, Json body) {
  net::MappingMsg msg{proposer, responder, kind, version, state, core::ToCbor(body)};
  if (Status s = publish_(msg); !s.ok()) spdlog::error("mapping message to {}: {}", responder, s.ToString());
}

void Negotiator::OnAnswer(const net::MappingMsg& m) {
  const Key key{m.responder, m.learner_kind};
  auto it = proposing_.find(key);
  if (it == proposing_.end() || it->second.version != m.version) return;  // late or unrelated
  Pending& p = it->second;
  auto body = core::FromCbor(m.body);
  std::map<std::string, std::string> pairs;
  std::string reason;
  if (body.ok()) {
    if (body->contains("pairs") && (*body)["pairs"].is_object())
      for (const auto& [k, v] : (*body)["pairs"].items())
        if (v.is_string()) pairs[k] = v.get<std::string>();
    if (body->contains("reason") && (*body)["reason"].is_string()) reason = (*body)["reason"].get<std::string>();
  }
  if (p.mine) {  // kappa / names: the responder accepts or rejects, never counters
    if (m.state == net::MappingState::kAccept) {
      Status s = StoreMapping(*p.mine);
      if (!s.ok()) return Finish(key, s);
      spdlog::info("mapping {}@{} with {}: agreed", m.learner_kind, m.version, m.responder);
      return Finish(key, store_->LatestMapping(m.responder, m.learner_kind));
    }
    if (m.state == net::MappingState::kPropose) return;
    stats_->Inc("mappings_refused_by_peer");
    return Finish(key, Status::FailedPrecondition(m.responder + " rejected the mapping: " +
                                                  (reason.empty() ? std::string("(no reason given)") : reason)));
  }
  switch (m.state) {
    case net::MappingState::kAccept: {
      Status s = Store(m.responder, m.learner_kind, m.version, p.own_to_peer, p.evidence);
      if (!s.ok()) return Finish(key, s);
      return Finish(key, store_->LatestMapping(m.responder, m.learner_kind));
    }
    case net::MappingState::kCounter: {
      for (const auto& [ours, theirs] : pairs) {
        auto mine = p.own_to_peer.find(ours);
        if (mine == p.own_to_peer.end() || mine->second != theirs) {
          Send(config_->robot_id, m.responder, m.learner_kind, m.version, net::MappingState::kReject, {}, nullptr,
               "counter-proposal pair " + ours + "=" + theirs + " is not supported by our evidence");
          return Finish(key, Status::FailedPrecondition(m.responder + " countered with pairs our evidence does not support"));
        }
      }
      Status s = Store(m.responder, m.learner_kind, m.version, pairs, p.evidence);
      if (!s.ok()) return Finish(key, s);
      Send(config_->robot_id, m.responder, m.learner_kind, m.version, net::MappingState::kAccept, pairs, nullptr, "");
      spdlog::info("mapping {}@{} with {}: accepted the counter-proposal {}", m.learner_kind, m.version, m.responder,
                   Describe(pairs));
      return Finish(key, store_->LatestMapping(m.responder, m.learner_kind));
    }
    case net::MappingState::kReject:
      stats_->Inc("mappings_refused_by_peer");
      return Finish(key, Status::FailedPrecondition(m.responder + " rejected the mapping: " + reason));
    case net::MappingState::kPropose:
      return;
  }
}

void Negotiator::Send(const std::string& proposer, const std::string& responder, const std::string& kind,
                      uint64_t version, net::MappingState state,
                      const std::map<std::string, std::string>& proposer_to_responder,
                      const transfer::PropertyMapping* evidence, const std::string& reason) {
  Json body = {{"pairs", proposer_to_responder}, {"reason", reason}};
  if (evidence) body["matrix"] = core::BinaryMatrix(evidence->matrix), body["samples"] = evidence->samples;
  net::MappingMsg msg{proposer, responder, kind, version, state, core::ToCbor(body)};
  if (Status s = publish_(msg); !s.ok()) spdlog::error("mapping message to {}: {}", responder, s.ToString());
}

Status Negotiator::Store(const std::string& peer, const std::string& kind, uint64_t version,
                         const std::map<std::string, std::string>& own_to_peer, const transfer::PropertyMapping& e) {
  core::Mapping m;
  m.peer = peer;
  m.kind = kind;
  m.version = version;
  m.pairs = Reverse(own_to_peer);  // core::Mapping: peer's name -> own name
  m.evidence = e.matrix;
  m.samples = uint64_t(e.samples);
  auto ev = Evidence(peer);
  if (ev.ok()) m.evidence_rows = ev->own_names, m.evidence_cols = ev->peer_names;
  return StoreMapping(m);
}

Status Negotiator::StoreMapping(const core::Mapping& m) {
  Status s = store_->PutMapping(m);
  if (!s.ok() && s.code() != Code::kAlreadyExists) {
    spdlog::error("store mapping {}: {}", m.Id(), s.ToString());
    return s;
  }
  stats_->Inc("mappings_agreed");
  on_agreed_(m);
  return Status::Ok();
}

void Negotiator::Finish(const Key& key, const Result<core::Mapping>& result) {
  auto it = proposing_.find(key);
  if (it == proposing_.end()) return;
  Done done = std::move(it->second.done);
  proposing_.erase(it);
  if (!result.ok()) spdlog::warn("mapping {} with {}: {}", key.second, key.first, result.status().message());
  done(result);
}

void Negotiator::ExpireLoop() {
  std::unique_lock<std::mutex> lock(timer_mu_);
  while (!stopping_) {
    if (next_deadline_) timer_cv_.wait_until(lock, *next_deadline_);
    else timer_cv_.wait(lock);
    if (stopping_) return;
    if (next_deadline_ && Clock::now() >= *next_deadline_) {
      next_deadline_.reset();
      control_->Post([this] {
        const auto now = Clock::now();
        std::optional<Clock::time_point> next;
        std::vector<Key> expired;
        for (const auto& [key, p] : proposing_) {
          if (p.deadline <= now) expired.push_back(key);
          else if (!next || p.deadline < *next) next = p.deadline;
        }
        for (const auto& key : expired) {
          stats_->Inc("mappings_timed_out");
          // Withdraw the proposal: rmx/Mapping is transient-local, so without this a peer that comes
          // back later would still be handed the proposal we gave up on, and agree to it alone.
          Send(config_->robot_id, key.first, key.second, proposing_[key].version, net::MappingState::kReject, {},
               nullptr, "withdrawn: no answer within " + std::to_string(config_->negotiation_timeout_ms) + " ms");
          Finish(key, Status::Timeout(key.first + " did not answer the " + key.second + " mapping proposal within " +
                                      std::to_string(config_->negotiation_timeout_ms) + " ms"));
        }
        if (next) {
          std::lock_guard<std::mutex> l(timer_mu_);
          if (!next_deadline_ || *next < *next_deadline_) next_deadline_ = next;
          timer_cv_.notify_all();
        }
      });
    }
  }
}

}  // namespace rmx::daemon
