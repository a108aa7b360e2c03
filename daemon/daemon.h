// rmxd: wires the store, the learners, the data sources and the DDS bus together. Bus callbacks are
// handed to the control executor (peer table, model intake, cheap commands); training, evaluation,
// merging and publishing run on the learn executor, the only thread that touches learners.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/config.h"
#include "commit_queue.h"
#include "executor.h"
#include "learn/registry.h"
#include "learner_host.h"
#include "model_batcher.h"
#include "negotiator.h"
#include "net/bus.h"
#include "peer_table.h"
#include "security.h"
#include "stats.h"
#include "store/store.h"
#include "transfer.h"

namespace rmx::daemon {

class Daemon : public net::BusHandler {
 public:
  // Checks the learners' kinds and options against the registry (kInvalidArgument naming the
  // config field) and opens the store (kIo / kCorrupt). Nothing joins DDS yet.
  static Result<std::unique_ptr<Daemon>> Create(const core::Config& config);
  ~Daemon() override;

  // Restores learners, joins DDS, announces, republishes the latest models and starts the data
  // sources. kIo when DDS cannot be joined.
  Status Start();
  // Finishes the running task, tells peers we leave, closes DDS and the store. Idempotent.
  void Shutdown();

  // net::BusHandler (receive thread): each hands the sample to the control executor.
  void OnAnnounce(net::AnnounceMsg&& m) override;
  void OnPeerGone(const std::string& robot_id, bool clean) override;
  void OnModel(core::WireModel&& m) override;
  void OnMembership(net::MembershipMsg&& m) override;
  void OnCertainty(net::CertaintyMsg&& m) override;
  void OnLabel(net::LabelMsg&& m) override;
  void OnMapping(net::MappingMsg&& m) override;
  void OnCommand(net::CommandMsg&& m) override;
  void OnManifest(net::ManifestMsg&& m) override;
  void OnChunkRequest(net::ChunkRequestMsg&& r) override;
  void OnRevocation(net::RevocationMsg&& m) override;
  void OnChunk(net::ChunkMsg&& c) override { transfer_->OnChunk(std::move(c)); }

 private:
  Daemon(core::Config config, std::unique_ptr<store::Store> store, std::unique_ptr<Security> security);

  // Model intake (model_intake.cc, control executor): verify, validate and deduplicate each model,
  // store the batch's survivors in one transaction, count and log each, then offer them to learners.
  void IntakeModels(std::vector<core::WireModel>& batch);  // payloads move out and back
  void CheckMembership(net::MembershipMsg& m);   // control executor; queues it for the next commit
  void CommitMemberships(std::vector<store::ContextRecord>&& records);
  void CheckCertainty(const net::CertaintyMsg& m);  // the same for certainties
  void CommitCertainties(std::vector<store::CertaintyRecord>&& records);
  // Counts each stored record as `what`_received and each failed one as `what`_dropped/store, logged
  // with its id; returns how many were stored.
  size_t CountCommitted(const std::string& what, const std::vector<Status>& results,
                        const std::function<std::string(size_t)>& id);
  void DropModel(const core::WireModel& wire, const std::string& reason, const std::string& detail);
  void MergeReceived(const core::Model& peer);  // learn executor
  // Learn executor helpers.
  void RunSources();
  void TrainAndPublish(const std::string& learner);
  Status Publish(const core::WireModel& wire);
  void Announce();
  // Copies what the control executor may show of the learners (their feature spaces and stats), so
  // that it never reads a learner while the learn executor changes it. Learn executor or Start only.
  void RefreshLearnerViews();
  std::vector<std::string> OwnFeatureSpace(const std::string& learner) const;
  std::vector<std::string> PeerFeatureSpace(const std::string& peer, const std::string& kind) const;  // control

  // Commands (commands.cc). A handler returns the reply body, or a Status whose code maps to the
  // reply code (kInvalidArgument / kNotFound -> 2 usage, others -> 1).
  using Reply = Result<core::Bytes>;
  void HandleCommand(const net::CommandMsg& cmd);
  void SendReply(const net::CommandMsg& cmd, const Reply& reply);
  Reply CmdPeers(const core::Bytes& args);
  Reply CmdModels(const core::Bytes& args);
  Reply CmdShow(const core::Bytes& args);
  Reply CmdStats(const core::Bytes& args);
  Reply CmdTransfers(const core::Bytes& args);  // in-flight and recent chunked transfers (transfer.h)
  Reply CmdTrain(const core::Bytes& args);
  Reply CmdPublish(const core::Bytes& args);
  Reply CmdIngest(const core::Bytes& args);
  Reply CmdEval(const core::Bytes& args);
  Reply CmdObserve(const core::Bytes& args);
  Reply CmdMappings(const core::Bytes& args);
  Reply CmdPredict(const core::Bytes& args);
  Reply ObserveCertainties(const std::vector<std::string>& learners, const core::Dataset& rows);
  void CmdNegotiate(const net::CommandMsg& cmd);  // answers asynchronously
  // Chained learning (labeling.cc). IntakeLabel runs on the control executor, the rest on the learn
  // executor.
  void IntakeLabel(const net::LabelMsg& m);
  Reply CmdTeach(const core::Bytes& args);
  Result<long> IngestShared(const std::string& learner, const core::Dataset& rows);
  long SharedCount(const std::string& learner) const;
  Result<TrainOutcome> TrainChained(const std::string& learner);
  void OfferLatest(const std::string& peer, const std::string& kind);  // learn executor

  core::Config config_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<Security> security_;  // signatures, revocation, DDS Security section (security.h)
  learn::Registry registry_;
  Stats stats_;
  PeerTable peers_;
  LearnerHost host_;
  std::unique_ptr<Transfer> transfer_;  // chunked transfer (transfer.h); created before bus_
  std::unique_ptr<net::Bus> bus_;
  std::unique_ptr<Negotiator> negotiator_;  // control executor
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  // When the latest received membership was stored, on this host's monotonic clock (µs; 0: none yet).
  // In stats, so a benchmark on the same host can time publish -> stored without its own poll.
  std::atomic<int64_t> last_membership_stored_us_{0};
  std::atomic<int64_t> last_membership_taken_us_{0};  // taken from DDS (the reader's listener)
  uint64_t incarnation_ = 0;
  mutable std::mutex views_mu_;
  std::map<std::string, std::vector<std::string>> feature_spaces_;  // learner -> feature space
  std::vector<std::pair<std::string, learn::LearnerStats>> learner_stats_;

  // Replies by request id, so a resent command is answered again, not run again.
  std::mutex replies_mu_;
  std::map<std::string, std::optional<net::ReplyMsg>> replies_;  // nullopt = still running
  std::deque<std::string> reply_order_;

  std::unique_ptr<ModelBatcher> models_in_;  // received models -> IntakeModels on control_
  // Checked memberships and certainties waiting to be stored, one transaction for what was checked
  // until the commit runs (commit_queue.h). Control executor only; created with control_.
  std::unique_ptr<CommitQueue<store::ContextRecord>> memberships_checked_;
  std::unique_ptr<CommitQueue<store::CertaintyRecord>> certainties_checked_;

  // Declared last: destroyed first, so no task outlives what it uses.
  std::unique_ptr<Executor> learn_;
  std::unique_ptr<Executor> control_;
  bool shut_down_ = false;
};

}  // namespace rmx::daemon
