#include "net/qos.h"

namespace rmx::net {
namespace {

Qos Reliable(dds_duration_t max_blocking) {
  Qos q(dds_create_qos());
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, max_blocking);
  return q;
}

void TransientLocalLast1(dds_qos_t* q) {
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED);
}

}  // namespace

Qos AnnounceQos(int lease_ms) {
  Qos q = Reliable(DDS_SECS(1));
  TransientLocalLast1(q.get());
  dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(lease_ms));
  // Without auto-dispose, a crashed robot's instance goes NOT_ALIVE_NO_WRITERS while a clean exit
  // disposes it explicitly: peers can tell "lost" from "left".
  dds_qset_writer_data_lifecycle(q.get(), false);
  return q;
}

Qos ModelQos() {
  // Large models need time to drain the writer history: see docs/performance.md.
  Qos q = Reliable(DDS_SECS(30));
  TransientLocalLast1(q.get());
  return q;
}

Qos StreamQos() {
  Qos q = Reliable(DDS_SECS(2));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  return q;
}

Qos ChunkQos() {
  Qos q = Reliable(DDS_SECS(30));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  return q;
}

Qos MappingQos() {
  Qos q = Reliable(DDS_SECS(2));
  TransientLocalLast1(q.get());
  return q;
}

Qos CommandQos(const std::string& user_data) {
  Qos q = Reliable(DDS_SECS(5));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  return user_data.empty() ? std::move(q) : Tagged(std::move(q), user_data);
}

Qos Tagged(Qos q, const std::string& robot_id) {
  dds_qset_userdata(q.get(), robot_id.data(), robot_id.size());
  return q;
}

}  // namespace rmx::net
