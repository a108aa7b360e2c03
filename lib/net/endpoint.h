// Typed writers and readers over the generated IDL types. Only lib/net includes this.
#pragma once

#include <functional>
#include <string>

#include "net/convert.h"
#include "net/dds_entity.h"
#include "net/qos.h"

namespace rmx::net {

template <typename Msg> struct Topic;
template <> struct Topic<AnnounceMsg> { using Idl = rmx_Announce; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Announce_desc; static constexpr const char* kName = "rmx/Announce"; };
template <> struct Topic<core::WireModel> { using Idl = rmx_Model; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Model_desc; static constexpr const char* kName = "rmx/Model2"; };
template <> struct Topic<MembershipMsg> { using Idl = rmx_Membership; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Membership_desc; static constexpr const char* kName = "rmx/Membership"; };
template <> struct Topic<CertaintyMsg> { using Idl = rmx_Certainty; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Certainty_desc; static constexpr const char* kName = "rmx/Certainty"; };
template <> struct Topic<LabelMsg> { using Idl = rmx_Label; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Label_desc; static constexpr const char* kName = "rmx/Label"; };
template <> struct Topic<MappingMsg> { using Idl = rmx_Mapping; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Mapping_desc; static constexpr const char* kName = "rmx/Mapping"; };
template <> struct Topic<CommandMsg> { using Idl = rmx_Command; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Command_desc; static constexpr const char* kName = "rmx/Command"; };
template <> struct Topic<ManifestMsg> { using Idl = rmx_ModelManifest; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_ModelManifest_desc; static constexpr const char* kName = "rmx/ModelManifest2"; };
template <> struct Topic<ChunkRequestMsg> { using Idl = rmx_ChunkRequest; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_ChunkRequest_desc; static constexpr const char* kName = "rmx/ChunkRequest"; };
template <> struct Topic<ChunkMsg> { using Idl = rmx_Chunk; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Chunk_desc; static constexpr const char* kName = "rmx/Chunk"; };
template <> struct Topic<SharedChunkMsg> { using Idl = rmx_SharedChunk; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_SharedChunk_desc; static constexpr const char* kName = "rmx/SharedChunk"; };
template <> struct Topic<RevocationMsg> { using Idl = rmx_Revocation; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Revocation_desc; static constexpr const char* kName = "rmx/Revocation"; };
template <> struct Topic<ReplyMsg> { using Idl = rmx_Reply; static constexpr const dds_topic_descriptor_t* kDesc = &rmx_Reply_desc; static constexpr const char* kName = "rmx/Reply"; };

// The sample to hand to dds_write: the IDL struct itself, or the struct inside a holder that owns
// converted buffers (convert.h).
template <typename T> const void* IdlPtr(const T& s) { return &s; }
inline const void* IdlPtr(const ManifestIdl& h) { return &h.s; }
inline const void* IdlPtr(const MembershipIdl& h) { return &h.s; }
inline const void* IdlPtr(const ChunkRequestIdl& h) { return &h.s; }

// Creates (or finds) the topic of Msg in participant `pp`.
template <typename Msg>
Result<dds_entity_t> MakeTopic(dds_entity_t pp) {
  return Checked(dds_create_topic(pp, Topic<Msg>::kDesc, Topic<Msg>::kName, nullptr, nullptr),
                 std::string("create topic ") + Topic<Msg>::kName);
}

// A writer or reader (`create`: dds_create_writer or dds_create_reader) of Msg's topic.
template <typename Msg, typename Create>
Result<dds_entity_t> MakeEndpoint(dds_entity_t pp, const Qos& qos, Create create, const char* what) {
  RMX_ASSIGN_OR_RETURN(dds_entity_t tp, MakeTopic<Msg>(pp));
  return Checked(create(pp, tp, qos.get(), nullptr), std::string(what) + Topic<Msg>::kName);
}

template <typename Msg>
class Writer {
 public:
  static Result<Writer> Create(dds_entity_t pp, const Qos& qos) {
    RMX_ASSIGN_OR_RETURN(dds_entity_t wr, MakeEndpoint<Msg>(pp, qos, dds_create_writer, "create writer "));
    Writer w;
    w.wr_ = wr;
    return w;
  }
  Status Write(const Msg& m) const {
    auto s = ToIdl(m);
    return DdsStatus(dds_write(wr_, IdlPtr(s)), std::string("write ") + Topic<Msg>::kName);
  }
  // Frees the instance on both sides (volatile streams: one instance per context id).
  Status Unregister(const Msg& m) const {
    auto s = ToIdl(m);
    return DdsStatus(dds_unregister_instance(wr_, IdlPtr(s)), std::string("unregister ") + Topic<Msg>::kName);
  }
  Status Dispose(const Msg& m) const {
    auto s = ToIdl(m);
    return DdsStatus(dds_dispose(wr_, IdlPtr(s)), std::string("dispose ") + Topic<Msg>::kName);
  }
  dds_entity_t get() const { return wr_; }

 private:
  dds_entity_t wr_ = 0;  // owned by the participant
};

template <typename Msg>
class Reader {
 public:
  static Result<Reader> Create(dds_entity_t pp, const Qos& qos) {
    RMX_ASSIGN_OR_RETURN(dds_entity_t rd, MakeEndpoint<Msg>(pp, qos, dds_create_reader, "create reader "));
    Reader r;
    r.rd_ = rd;
    return r;
  }
  // Takes everything available. `on_data` gets each valid sample; `on_gone` (optional) gets the key
  // of each instance that went NOT_ALIVE (disposed = true when its writer disposed it, false when the
  // writer vanished or lost liveliness).
  int TakeAll(const std::function<void(Msg&&, const dds_sample_info_t&)>& on_data,
              const std::function<void(Msg&&, bool disposed)>& on_gone = nullptr) const {
    constexpr int kBatch = 16;
    int total = 0;
    for (;;) {
      void* buf[kBatch] = {nullptr};
      dds_sample_info_t si[kBatch];
      int n = dds_take(rd_, buf, si, kBatch, kBatch);
      if (n <= 0) break;
      for (int i = 0; i < n; i++) {
        if (on_gone && si[i].instance_state != DDS_IST_ALIVE) {
          // Departure, with or without data. An invalid sample carries only the key fields, and the
          // instance may already be gone: read the key from the sample, not through its handle.
          on_gone(FromIdl(*static_cast<const typename Topic<Msg>::Idl*>(buf[i])),
                  si[i].instance_state == DDS_IST_NOT_ALIVE_DISPOSED);
        } else if (si[i].valid_data) {
          on_data(FromIdl(*static_cast<const typename Topic<Msg>::Idl*>(buf[i])), si[i]);
        }
      }
      dds_return_loan(rd_, buf, n);
      total += n;
      if (n < kBatch) break;
    }
    return total;
  }
  dds_entity_t get() const { return rd_; }

 private:
  dds_entity_t rd_ = 0;  // owned by the participant
};

}  // namespace rmx::net
