// Mapping negotiation over rmx/Mapping (DESIGN.md flow 4). A robot proposes a mapping computed from
// its shared-context evidence; the peer checks it against its own evidence and accepts (both store
// it), counters with the pairs both sides support (the proposer accepts if its evidence supports
// them), or rejects with a reason. A proposer that hears nothing within the timeout gives up cleanly.
// All calls on the daemon's control executor except the expiry thread, which only posts to it.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/config.h"
#include "core/mapping.h"
#include "executor.h"
#include "learn/registry.h"
#include "net/messages.h"
#include "stats.h"
#include "store/store.h"
#include "mapping_methods.h"
#include "transfer/confusion_mapping.h"

namespace rmx::daemon {

class Negotiator {
 public:
  using Publish = std::function<Status(const net::MappingMsg&)>;
  using Done = std::function<void(const Result<core::Mapping>&)>;
  // The names a learner declares (its feature space): ours by learner name, a peer's by (peer, kind)
  // from its Announce. Called on the control executor; must be thread-safe.
  struct Names {
    std::function<std::vector<std::string>(const std::string& learner)> own;
    std::function<std::vector<std::string>(const std::string& peer, const std::string& kind)> peer;
  };

  Negotiator(const core::Config* config, store::Store* store, Stats* stats, Executor* control,
             const learn::Registry* registry, Names names, Publish publish,
             std::function<void(const core::Mapping&)> on_agreed);
  ~Negotiator();

  // Starts negotiating the mapping for `kind` with `peer`; `done` gets the agreed mapping or why not
  // (kFailedPrecondition: no evidence / rejected; kTimeout: no answer; kUnsupported: kind has no
  // mapping method).
  void Propose(const std::string& peer, const std::string& kind, Done done);
  // A Mapping sample from a peer.
  void OnMessage(const net::MappingMsg& m);

  // Paired shared-context evidence with `peer` from the store (kFailedPrecondition when too thin).
  Result<transfer::PairedMemberships> Evidence(const std::string& peer) const;

 private:
  struct Pending {
    uint64_t version = 0;
    std::optional<core::Mapping> mine;               // kappa / names: what we store when accepted
    std::map<std::string, std::string> own_to_peer;  // what we proposed (or countered)
    transfer::PropertyMapping evidence;
    std::chrono::steady_clock::time_point deadline;
    Done done;  // set on the proposer's side
  };
  using Key = std::pair<std::string, std::string>;  // (peer, kind)

  Result<transfer::PropertyMapping> Compute(const std::string& peer, const std::string& kind) const;
  learn::MappingMethod MethodOf(const std::string& kind) const;
  // Our first learner of `kind` (its config), or nullptr.
  const core::LearnerConfig* OwnLearner(const std::string& kind) const;
  // Kappa / names methods (mapping_methods.h): our proposal, and our answer to a peer's.
  Result<core::Mapping> ProposeOther(const std::string& peer, const std::string& kind, uint64_t version) const;
  Result<core::Mapping> AnswerOther(const std::string& peer, const std::string& kind, uint64_t version,
                                    const core::Json& body) const;
  Result<KappaEvidence> KappaEvidenceWith(const std::string& peer, const std::string& kind) const;
  void OnOtherProposal(const net::MappingMsg& m);
  void SendBody(const std::string& proposer, const std::string& responder, const std::string& kind,
                uint64_t version, net::MappingState state, core::Json body);
  Status StoreMapping(const core::Mapping& m);
  void OnProposal(const net::MappingMsg& m);
  void OnAnswer(const net::MappingMsg& m);
  void Send(const std::string& proposer, const std::string& responder, const std::string& kind, uint64_t version,
            net::MappingState state, const std::map<std::string, std::string>& proposer_to_responder,
            const transfer::PropertyMapping* evidence, const std::string& reason);
  Status Store(const std::string& peer, const std::string& kind, uint64_t version,
               const std::map<std::string, std::string>& own_to_peer, const transfer::PropertyMapping& evidence);
  void Finish(const Key& key, const Result<core::Mapping>& result);
  void ExpireLoop();

  const core::Config* config_;
  store::Store* store_;
  const learn::Registry* registry_;
  Names names_;
  Stats* stats_;
  Executor* control_;
  Publish publish_;
  std::function<void(const core::Mapping&)> on_agreed_;
  std::map<Key, Pending> proposing_;  // we proposed, waiting for the peer
  std::map<Key, Pending> countering_; // we countered, waiting for the proposer's accept

  std::mutex timer_mu_;
  std::condition_variable timer_cv_;
  std::optional<std::chrono::steady_clock::time_point> next_deadline_;
  bool stopping_ = false;
  std::thread timer_;
};

}  // namespace rmx::daemon
