// An agreed correspondence between two robots' feature spaces for one learner kind: named pairs
// (peer name -> own name), optional scalar relations (e.g. kappa) and the evidence it rests on.
// Built by lib/transfer, stored by lib/store, carried by rmx/Mapping, consumed by Learner::Merge.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace rmx::core {

// How the values of paired features correspond, learned from shared observations (optional; the
// property mapping's, lib/transfer/value_map.h). In its space, own value i ≈ Σ_j weights(i, j) ·
// peer value j + weights(i, peer.size()).
struct ValueMap {
  // "membership^(1/T)": memberships read as s^(1/T) (T = temperature); "" = no value map.
  std::string space;
  double temperature = 0;
  std::vector<std::string> peer;  // the peer's feature names, one per column before the constant
  std::vector<std::string> own;   // own feature names, one per row
  Eigen::MatrixXd weights;        // own.size() × (peer.size() + 1)

  bool empty() const { return space.empty(); }
  // x (the peer's values, NaN = missing, in `peer_names` order) carried into own values, in `own`
  // order: W·[u;1] read back to memberships (clamped to [0, 1]) when every input is present, else
  // all NaN (the caller then copies paired values as they are).
  Eigen::VectorXd Apply(const std::vector<std::string>& peer_names, const Eigen::VectorXd& x) const;
};

struct Mapping {
  std::string peer;                               // the other robot
  std::string kind;                               // learner kind it serves
  uint64_t version = 0;                           // agreed version, monotonic per (peer, kind)
  std::map<std::string, std::string> pairs;       // peer's name -> own name; unmapped names are absent
  std::map<std::string, double> scalars;          // e.g. {"kappa": 1.7}
  Eigen::MatrixXd evidence;                       // e.g. the confusion matrix, rows = own names
  std::vector<std::string> evidence_rows, evidence_cols;
  uint64_t samples = 0;                           // how many paired observations it rests on
  ValueMap values;                                // how paired values correspond; empty = as they are

  bool IsIdentity() const { return pairs.empty() && scalars.empty(); }
  // "peer:kind@version", or "identity" for the empty mapping.
  std::string Id() const {
    return IsIdentity() && version == 0 ? "identity" : peer + ":" + kind + "@" + std::to_string(version);
  }
  static Mapping Identity() { return {}; }
};

}  // namespace rmx::core
