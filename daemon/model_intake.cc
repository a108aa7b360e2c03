// Model intake: what rmxd does with received models (a batch of whole samples from ModelBatcher, or
// one reassembled chunked model), on the control executor.
#include <spdlog/spdlog.h>

#include <optional>

#include "daemon.h"

namespace rmx::daemon {

void Daemon::DropModel(const core::WireModel& wire, const std::string& reason, const std::string& detail) {
  stats_.Inc("models_dropped");
  stats_.Inc("models_dropped/" + reason);
  spdlog::warn("dropped model {} ({} bytes): {}: {}", core::ModelId(wire.owner, wire.learner, wire.version),
               wire.ByteSize(), reason, detail);
}

void Daemon::IntakeModels(std::vector<core::WireModel>& batch) {
  // Each model on its own first: a bad one is dropped and counted and stops no other.
  std::vector<const core::WireModel*> keep;
  std::vector<core::Model> opened;
  // What this batch already keeps per (owner, learner): its highest version and that one's checksum,
  // so that a repeat or an older version later in the same batch is judged as if it were stored.
  std::map<std::pair<std::string, std::string>, std::pair<uint64_t, std::string>> kept;
  const bool merge = config_.merge_policy == "auto";
  for (core::WireModel& wire : batch) {
    auto drop = [&](const std::string& reason, const std::string& detail) { DropModel(wire, reason, detail); };
    if (wire.owner == config_.robot_id) {
      drop("own_robot_id", "a peer publishes under our robot id");
      continue;
    }
    // Signature and revocation first: nothing of an unverified model is decoded.
    if (std::string detail, reason = security_->CheckModel(wire, &detail); !reason.empty()) {
      drop(reason, detail);
      continue;
    }
    // A repeat of a version held whole under the same checksum (a peer's transient-local copy, sent
    // again to every reader that joins) is counted before it is hashed or decoded: nothing of it is
    // kept. A repeat whose held payload file was lost goes on, and the store writes the file back.
    const auto key = std::make_pair(wire.owner, wire.learner);
    const auto in_batch = kept.find(key);
    // Of this very version, in the batch or the store (which this loop does not change).
    const std::optional<std::string> held_checksum =
        in_batch != kept.end() && in_batch->second.first == wire.version
            ? std::optional<std::string>(in_batch->second.second)
            : store_->HeldChecksum(wire.owner, wire.learner, wire.version);
    if (held_checksum == wire.checksum) {
      stats_.Inc("models_duplicate");
      continue;
    }
    // Verify before decoding anything. Open hashes the envelope; the store trusts that check. The
    // payload moves into the model (no copy); a drop hands it back first, and so does a kept model,
    // for the store.
    auto model = core::OpenTakingPayload(wire);
    if (!model.ok()) {
      const auto& s = model.status();
      drop(s.code() == Code::kUnsupported                          ? "newer_schema"
           : s.message().find("checksum") != std::string::npos ? "checksum"
                                                                   : "decode",
           s.message());
      continue;
    }
    auto drop_opened = [&](const std::string& reason, const std::string& detail) {
      wire.payload = std::move(model->payload);
      drop(reason, detail);
    };
    if (!registry_.Find(wire.kind)) {
      drop_opened("unknown_kind", "kind '" + wire.kind + "' is not known to this build");
      continue;
    }
    if (Status s = registry_.Validate(*model); !s.ok()) {
      drop_opened(s.code() == Code::kUnsupported ? "newer_schema" : "decode", s.message());
      continue;
    }
    // A stale version, or this version under another checksum, never replaces what we hold (or what
    // this batch keeps).
    if (held_checksum) {
      drop_opened("conflict", "version already held with another checksum");
      continue;
    }
    if ((in_batch != kept.end() && in_batch->second.first > wire.version) ||
        store_->MaxVersion(wire.owner, wire.learner) > wire.version) {
      drop_opened("stale", "a newer version is held");
      continue;
    }
    kept[key] = {wire.version, wire.checksum};
    if (merge) wire.payload = model->payload;  // the merge gets the model, the store the wire
    else wire.payload = std::move(model->payload);
    keep.push_back(&wire);
    opened.push_back(std::move(model).value());
  }
  if (keep.empty()) return;
  // One transaction for the batch: a model counts as received only once it is committed.
  std::vector<Status> results;
  (void)store_->PutReceivedModels(keep, &results);  // a failed transaction sets every result
  for (size_t i = 0; i < keep.size(); i++) {
    const core::WireModel& wire = *keep[i];
    if (!results[i].ok()) {
      DropModel(wire, "store", results[i].ToString());
      continue;
    }
    stats_.Inc("models_received");
    spdlog::info("received model {} ({} bytes, kind {})", core::ModelId(wire.owner, wire.learner, wire.version),
                 wire.ByteSize(), wire.kind);
    if (merge)
      learn_->Post([this, m = std::move(opened[i])] { MergeReceived(m); });
  }
}

}  // namespace rmx::daemon
