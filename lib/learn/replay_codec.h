// The payload of a "replay" model (learn/replay_learner.h), binary CBOR with every weight a binary
// little-endian matrix (core/cbor.h; nets as learn/mlp.h EncodeMlp). Schema 2:
//   {"inputs": [dimension names], "labels": [declared labels, maybe none], "updates": UPDATEs so far,
//    "scaler": {"mean": D, "scale": D} or null (identity), "share_reservoir": bool (absent = true),
//    "classes": [{"name", "count": samples it last trained on, "support": real samples behind it,
//                 "encoder": D -> Z, "decoder": Z -> D, "discriminator": D -> 2 (softmax),
//                 "residual": D or null, "reservoir": n x D matrix or null, "reservoir_seen"}]}
// Schema 1 had no scaler, support, residual or reservoir (support reads as count).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/model.h"
#include "learn/replay_class.h"

namespace rmx::learn {

struct ReplayPayload {
  std::vector<std::string> inputs, labels;
  uint64_t updates = 0;
  ReplayScaler scaler;
  std::vector<ReplayClass> classes;
  bool share_reservoir = true;  // the owner lets peers merge its reservoir's rows
};

core::Bytes EncodeReplayPayload(const ReplayPayload& p);

// kCorrupt naming the problem: a field missing or mistyped, nets whose sizes do not chain or do not
// fit the inputs and the code, a non-finite number, a non-positive scale, duplicate or empty names,
// a class outside the declared labels.
Result<ReplayPayload> DecodeReplayPayload(const core::Bytes& payload, uint32_t schema);

}  // namespace rmx::learn
