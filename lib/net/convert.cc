#include "net/convert.h"

namespace rmx::net {
namespace {

char* Str(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string Str(const char* s) { return s ? std::string(s) : std::string(); }

dds_sequence_octet Octets(const core::Bytes& b) {
  dds_sequence_octet q{};
  q._buffer = const_cast<uint8_t*>(b.data());
  q._length = q._maximum = uint32_t(b.size());
  q._release = false;
  return q;
}
core::Bytes Octets(const dds_sequence_octet& q) {
  return q._buffer ? core::Bytes(q._buffer, q._buffer + q._length) : core::Bytes();
}

dds_sequence_double Doubles(const std::vector<double>& v) {
  dds_sequence_double q{};
  q._buffer = const_cast<double*>(v.data());
  q._length = q._maximum = uint32_t(v.size());
  q._release = false;
  return q;
}
std::vector<double> Doubles(const dds_sequence_double& q) {
  return q._buffer ? std::vector<double>(q._buffer, q._buffer + q._length) : std::vector<double>();
}

constexpr size_t kDigestBytes = 32;

// Hex digests <-> 32 raw bytes each. A malformed hex digest becomes zero bytes (it then matches no chunk).
core::Bytes RawDigests(const std::vector<std::string>& hex) {
  core::Bytes out(hex.size() * kDigestBytes, 0);
  auto nibble = [](char c) -> int {
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
  };
  for (size_t i = 0; i < hex.size(); i++) {
    if (hex[i].size() != 2 * kDigestBytes) continue;
    for (size_t b = 0; b < kDigestBytes; b++) {
      const int hi = nibble(hex[i][2 * b]), lo = nibble(hex[i][2 * b + 1]);
      if (hi < 0 || lo < 0) break;
      out[i * kDigestBytes + b] = uint8_t(hi << 4 | lo);
    }
  }
  return out;
}
std::vector<std::string> HexDigests(const dds_sequence_octet& q) {
  static const char* kHex = "0123456789abcdef";
  std::vector<std::string> out;
  if (!q._buffer) return out;
  for (size_t i = 0; i + kDigestBytes <= q._length; i += kDigestBytes) {
    std::string h(2 * kDigestBytes, '0');
    for (size_t b = 0; b < kDigestBytes; b++) {
      h[2 * b] = kHex[q._buffer[i + b] >> 4];
      h[2 * b + 1] = kHex[q._buffer[i + b] & 15];
    }
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace

ManifestIdl ToIdl(const ManifestMsg& m) {
  ManifestIdl h;
  h.digests = RawDigests(m.digests);
  rmx_ModelManifest& s = h.s;
  s.owner = Str(m.owner);
  s.learner = Str(m.learner);
  s.kind = Str(m.kind);
  s.version = m.version;
  s.schema = m.schema;
  s.checksum = Str(m.checksum);
  s.meta = Octets(m.meta);
  s.payload_bytes = m.payload_bytes;
  s.digests = Octets(h.digests);  // the vector's buffer does not move with the holder
  s.sizes._buffer = const_cast<uint32_t*>(m.sizes.data());
  s.sizes._length = s.sizes._maximum = uint32_t(m.sizes.size());
  s.sizes._release = false;
  s.signature = Octets(m.signature);
  return h;
}

ChunkRequestIdl ToIdl(const ChunkRequestMsg& m) {
  ChunkRequestIdl h;
  h.digests = RawDigests(m.digests);
  h.s.requester = Str(m.requester);
  h.s.owner = Str(m.owner);
  h.s.learner = Str(m.learner);
  h.s.version = m.version;
  h.s.digests = Octets(h.digests);
  return h;
}

rmx_Chunk ToIdl(const ChunkMsg& m) {
  rmx_Chunk s{};
  s.requester = Str(m.requester);
  s.digest = Str(m.digest);
  s.data = Octets(m.data);
  return s;
}

ManifestMsg FromIdl(const rmx_ModelManifest& s) {
  ManifestMsg m{Str(s.owner), Str(s.learner), Str(s.kind), s.version, s.schema, Str(s.checksum), Octets(s.meta),
                s.payload_bytes, HexDigests(s.digests), {}, Octets(s.signature)};
  if (s.sizes._buffer) m.sizes.assign(s.sizes._buffer, s.sizes._buffer + s.sizes._length);
  return m;
}

ChunkRequestMsg FromIdl(const rmx_ChunkRequest& s) {
  return {Str(s.requester), Str(s.owner), Str(s.learner), s.version, HexDigests(s.digests)};
}

ChunkMsg FromIdl(const rmx_Chunk& s) { return {Str(s.requester), Str(s.digest), Octets(s.data)}; }

rmx_Announce ToIdl(const AnnounceMsg& m) {
  rmx_Announce s{};
  s.robot_id = Str(m.robot_id);
  s.software = Str(m.software);
  s.protocol = m.protocol;
  s.incarnation = m.incarnation;
  s.body = Octets(m.body);
  return s;
}

rmx_Model ToIdl(const core::WireModel& m) {
  rmx_Model s{};
  s.owner = Str(m.owner);
  s.learner = Str(m.learner);
  s.kind = Str(m.kind);
  s.version = m.version;
  s.schema = m.schema;
  s.checksum = Str(m.checksum);
  s.meta = Octets(m.meta);
  s.payload = Octets(m.payload);
  s.signature = Octets(m.signature);
  return s;
}

rmx_Revocation ToIdl(const RevocationMsg& m) {
  rmx_Revocation s{};
  s.issuer = Str(m.issuer);
  s.serial = m.serial;
  s.body = Octets(m.body);
  s.signature = Octets(m.signature);
  return s;
}

RevocationMsg FromIdl(const rmx_Revocation& s) { return {Str(s.issuer), s.serial, Octets(s.body), Octets(s.signature)}; }

rmx_Membership ToIdl(const MembershipMsg& m) {
  rmx_Membership s{};
  s.robot_id = Str(m.robot_id);
  s.context_id = Str(m.context_id);
  s.stamp_ms = m.stamp_ms;
  s.values = Doubles(m.values);
  s.body = Octets(m.body);
  return s;
}

rmx_Certainty ToIdl(const CertaintyMsg& m) {
  rmx_Certainty s{};
  s.robot_id = Str(m.robot_id);
  s.learner = Str(m.learner);
  s.context_id = Str(m.context_id);
  s.prediction = m.prediction;
  s.certainty_score = m.certainty;
  s.body = Octets(m.body);
  return s;
}

rmx_Label ToIdl(const LabelMsg& m) {
  rmx_Label s{};
  s.teacher = Str(m.teacher);
  s.context_id = Str(m.context_id);
  s.label_name = Str(m.label);
  s.confidence = m.confidence;
  s.depth = m.depth;
  s.body = Octets(m.body);
  return s;
}

rmx_Mapping ToIdl(const MappingMsg& m) {
  rmx_Mapping s{};
  s.proposer = Str(m.proposer);
  s.responder = Str(m.responder);
  s.learner_kind = Str(m.learner_kind);
  s.version = m.version;
  s.state = uint32_t(m.state);
  s.body = Octets(m.body);
  return s;
}

rmx_Command ToIdl(const CommandMsg& m) {
  rmx_Command s{};
  s.request_id = Str(m.request_id);
  s.client_id = Str(m.client_id);
  s.target = Str(m.target);
  s.verb = Str(m.verb);
  s.body = Octets(m.body);
  return s;
}

rmx_Reply ToIdl(const ReplyMsg& m) {
  rmx_Reply s{};
  s.request_id = Str(m.request_id);
  s.robot_id = Str(m.robot_id);
  s.client_id = Str(m.client_id);
  s.code = m.code;
  s.error = Str(m.error);
  s.body = Octets(m.body);
  return s;
}

AnnounceMsg FromIdl(const rmx_Announce& s) {
  return {Str(s.robot_id), Str(s.software), s.protocol, s.incarnation, Octets(s.body)};
}

core::WireModel FromIdl(const rmx_Model& s) {
  core::WireModel m;
  m.owner = Str(s.owner);
  m.learner = Str(s.learner);
  m.kind = Str(s.kind);
  m.version = s.version;
  m.schema = s.schema;
  m.checksum = Str(s.checksum);
  m.meta = Octets(s.meta);
  m.payload = Octets(s.payload);
  m.signature = Octets(s.signature);
  return m;
}

MembershipMsg FromIdl(const rmx_Membership& s) {
  return {Str(s.robot_id), Str(s.context_id), s.stamp_ms, Doubles(s.values), Octets(s.body)};
}

CertaintyMsg FromIdl(const rmx_Certainty& s) {
  return {Str(s.robot_id), Str(s.learner), Str(s.context_id), s.prediction, s.certainty_score, Octets(s.body)};
}

LabelMsg FromIdl(const rmx_Label& s) {
  return {Str(s.teacher), Str(s.context_id), Str(s.label_name), s.confidence, s.depth, Octets(s.body)};
}

MappingMsg FromIdl(const rmx_Mapping& s) {
  return {Str(s.proposer), Str(s.responder), Str(s.learner_kind), s.version, MappingState(s.state), Octets(s.body)};
}

CommandMsg FromIdl(const rmx_Command& s) {
  return {Str(s.request_id), Str(s.client_id), Str(s.target), Str(s.verb), Octets(s.body)};
}

ReplyMsg FromIdl(const rmx_Reply& s) {
  return {Str(s.request_id), Str(s.robot_id), Str(s.client_id), s.code, Str(s.error), Octets(s.body)};
}

}  // namespace rmx::net
