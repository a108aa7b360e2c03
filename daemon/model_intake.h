// Model intake: what rmxd does with the models peers send, whole (a batch from ModelBatcher) or
// chunked (one reassembled envelope from the chunk fetcher), the same way for both: each model is
// checked on its own (own robot id, signature and revocation, repeat, checksum, known kind, payload
// decodes as its kind's Restore would, no conflict, not stale), the survivors of a batch are stored in
// one transaction, and each model gets an outcome. Every drop is counted (models_dropped/<reason>)
// and logged; a model counts as received once committed. Runs on one thread (the control executor).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/model.h"
#include "learn/registry.h"
#include "stats.h"
#include "store/tables.h"

namespace rmx::daemon {

// Who may send a model: the daemon's Security. "" when the model may be taken, else the drop reason.
class ModelVerifier {
 public:
  virtual ~ModelVerifier() = default;
  virtual std::string CheckModel(const core::WireModel& wire, std::string* detail) const = 0;
};

struct IntakeOutcome {
  enum class Result { kReceived, kDuplicate, kDropped };
  Result result = Result::kDropped;
  std::string reason;  // kDropped: the counter's suffix (models_dropped/<reason>)
  std::string detail;  // kDropped: what was wrong, for the log and the transfer book
  bool ok() const { return result != Result::kDropped; }
};

class ModelIntake {
 public:
  // `keep_opened`: received models are also handed back decoded (for merging); otherwise only stored.
  ModelIntake(std::string robot_id, const ModelVerifier* verifier, store::ModelTable* models,
              const learn::Registry* registry, Stats* stats, bool keep_opened);

  // Takes a batch in arrival order; one outcome per model, in the same order. Payloads move out and
  // back (each wire is as it came once this returns). `received` gets the decoded models that were
  // stored, when keep_opened.
  std::vector<IntakeOutcome> Take(std::vector<core::WireModel>& batch, std::vector<core::Model>* received);
  // A model larger than this on its own (meta + payload) is dropped as "quota": it would not fit in
  // its owner's store quota (config limits.peer_store_bytes) however much else were evicted. 0 = none.
  void set_peer_quota(uint64_t bytes) { peer_quota_ = bytes; }

 private:
  // What a batch already keeps per (owner, learner): its highest version and that one's checksum, so
  // that a repeat or an older version later in the same batch is judged as if it were stored.
  using Kept = std::map<std::pair<std::string, std::string>, std::pair<uint64_t, std::string>>;
  // The model's outcome when it stops here; nullopt when it goes on to be stored, decoded in `out`.
  std::optional<IntakeOutcome> Check(core::WireModel& wire, Kept& kept, core::Model* out);
  IntakeOutcome Drop(const core::WireModel& wire, const std::string& reason, const std::string& detail);

  const std::string robot_id_;
  const ModelVerifier* verifier_;
  store::ModelTable* models_;
  const learn::Registry* registry_;
  Stats* stats_;
  const bool keep_opened_;
  uint64_t peer_quota_ = 0;
};

}  // namespace rmx::daemon
