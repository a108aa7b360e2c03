// QoS profiles named by purpose. Only lib/net includes this.
#pragma once

#include <dds/dds.h>

#include <memory>
#include <string>

namespace rmx::net {

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

// Who I am: reliable, transient-local, keep-last 1, automatic liveliness with `lease_ms`.
Qos AnnounceQos(int lease_ms);
// Latest model per (owner, learner): reliable (long blocking time for large samples), transient-local,
// keep-last 1 so a late joiner gets the latest version of every learner.
Qos ModelQos();
// Shared-context streams (Membership, Certainty, Label): reliable, volatile, keep-all.
Qos StreamQos();
// Chunks: reliable, keep-all, volatile, with time for a large burst to drain.
Qos ChunkQos();
// Mapping negotiation: reliable, transient-local, keep-last 1 per (proposer, responder, kind).
Qos MappingQos();
// rmxctl request/reply: reliable, volatile, keep-all. `user_data` tags the endpoint with a robot id.
Qos CommandQos(const std::string& user_data = "");
// `q` with the endpoint tagged by `robot_id` (its user data), so that a peer can tell whose endpoint
// it matched (matched.h). Matching ignores user data.
Qos Tagged(Qos q, const std::string& robot_id);

}  // namespace rmx::net
