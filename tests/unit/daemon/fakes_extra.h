// Helpers for the daemon parts' tests beyond fakes.h: rows as a core::Dataset and as the CBOR
// arguments rmxctl sends for them, and a team PKI with revocation lists signed by its CA. Header-only.
#pragma once

#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "core/cbor.h"
#include "core/config.h"
#include "core/dataset.h"
#include "core/signature.h"
#include "net/messages.h"

namespace rmx::daemon::fake {

inline core::Dataset Rows(const std::vector<std::string>& features, const std::vector<std::vector<double>>& x,
                          const std::vector<std::string>& labels) {
  core::Dataset d;
  d.features = features;
  d.x.resize(long(x.size()), long(features.size()));
  for (size_t i = 0; i < x.size(); i++)
    for (size_t j = 0; j < features.size(); j++) d.x(long(i), long(j)) = x[i][j];
  d.labels = labels;
  return d;
}

// A learner of `kind` on sensor domain "d", or fed by the scores of `inputs_from` when given.
inline core::LearnerConfig LearnerOf(const std::string& name, const std::string& kind,
                                     std::vector<std::string> inputs_from = {}) {
  core::LearnerConfig c;
  c.name = name;
  c.kind = kind;
  c.domain = inputs_from.empty() ? "d" : "";
  c.inputs_from = std::move(inputs_from);
  return c;
}

// The arguments of a verb that carries rows (DatasetArg's form), plus `extra` fields.
inline core::Json RowsArgs(const core::Dataset& d, core::Json extra = core::Json::object()) {
  extra["features"] = d.features;
  extra["x"] = core::BinaryMatrix(d.x);
  extra["labels"] = d.labels;
  if (!d.context_ids.empty()) extra["context_ids"] = d.context_ids;
  return extra;
}

// A team made by config/security/make-team.sh in `dir` with certificates for `robots`; false on failure.
inline bool MakeTeam(const std::string& dir, const std::string& robots) {
  const std::string cmd = "bash " RMX_SOURCE_DIR "/config/security/make-team.sh " + dir + " " + robots + " >/dev/null";
  return std::system(cmd.c_str()) == 0;
}

// A revocation list of `team` as it travels: signed by the team CA, or (by_ca false) by `robot`'s key.
inline net::RevocationMsg Revocation(const std::string& team, uint64_t serial, std::set<std::string> revoked,
                                     bool by_ca = true, const std::string& robot = "") {
  auto signer = by_ca ? core::ModelSigner::Load(team + "/ca.pem", team + "/ca.key")
                      : core::ModelSigner::Load(team + "/" + robot + "/cert.pem", team + "/" + robot + "/key.pem");
  if (!signer.ok()) return {};
  core::RevocationList list;
  list.serial = serial;
  list.issued_ms = 1000 + int64_t(serial);
  list.revoked = std::move(revoked);
  auto sig = core::SignRevocationList(**signer, list);
  if (!sig.ok()) return {};
  return {"test", serial, core::EncodeRevocationList(list), *sig};
}

}  // namespace rmx::daemon::fake
