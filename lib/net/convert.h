// Conversion between the generated IDL structs (rmx.h) and the core-side messages. ToIdl() borrows
// the message's memory: the IDL struct is valid only while the message lives and must not be freed.
// FromIdl() copies everything out (safe to use after the loan is returned).
#pragma once

#include "core/model.h"
#include "net/messages.h"
#include "rmx.h"

namespace rmx::net {

rmx_Announce ToIdl(const AnnounceMsg& m);
rmx_Model ToIdl(const core::WireModel& m);
rmx_Certainty ToIdl(const CertaintyMsg& m);
rmx_Label ToIdl(const LabelMsg& m);
rmx_Mapping ToIdl(const MappingMsg& m);
rmx_Command ToIdl(const CommandMsg& m);
rmx_Reply ToIdl(const ReplyMsg& m);
rmx_Revocation ToIdl(const RevocationMsg& m);
rmx_Chunk ToIdl(const ChunkMsg& m);
rmx_SharedChunk ToIdl(const SharedChunkMsg& m);

// These own buffers for the raw digests: keep the holder alive while the IDL struct is used.
struct ManifestIdl {
  rmx_ModelManifest s{};
  core::Bytes digests;
};
struct MembershipIdl {
  rmx_Membership s{};
  core::Bytes body;  // CBOR {"names": [...]}
};
struct ChunkRequestIdl {
  rmx_ChunkRequest s{};
  core::Bytes digests;
};
ManifestIdl ToIdl(const ManifestMsg& m);
ChunkRequestIdl ToIdl(const ChunkRequestMsg& m);
MembershipIdl ToIdl(const MembershipMsg& m);

AnnounceMsg FromIdl(const rmx_Announce& s);
core::WireModel FromIdl(const rmx_Model& s);
MembershipMsg FromIdl(const rmx_Membership& s);
CertaintyMsg FromIdl(const rmx_Certainty& s);
LabelMsg FromIdl(const rmx_Label& s);
MappingMsg FromIdl(const rmx_Mapping& s);
CommandMsg FromIdl(const rmx_Command& s);
ReplyMsg FromIdl(const rmx_Reply& s);
RevocationMsg FromIdl(const rmx_Revocation& s);
ManifestMsg FromIdl(const rmx_ModelManifest& s);
ChunkRequestMsg FromIdl(const rmx_ChunkRequest& s);
ChunkMsg FromIdl(const rmx_Chunk& s);
SharedChunkMsg FromIdl(const rmx_SharedChunk& s);

}  // namespace rmx::net
