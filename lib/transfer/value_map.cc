#include "transfer/value_map.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace rmx::transfer {
namespace {

double ToU(double s, double t) { return std::pow(std::clamp(s, 0.0, 1.0), 1.0 / t); }

long Column(const std::vector<std::string>& names, const std::string& n) {
  const auto it = std::find(names.begin(), names.end(), n);
  return it == names.end() ? -1 : long(it - names.begin());
}

}  // namespace

Result<core::ValueMap> FitValueMap(const PairedMemberships& ev, const std::map<std::string, std::string>& pairs,
                                   const ValueMapOptions& o) {
  core::ValueMap map;
  std::vector<long> pcol, ocol;
  for (const auto& [peer, own] : pairs) {
    const long p = Column(ev.peer_names, peer), q = Column(ev.own_names, own);
    if (p < 0 || q < 0)
      return Status::InvalidArgument("value map: pair " + peer + " -> " + own + " is not in the shared evidence");
    map.peer.push_back(peer), map.own.push_back(own);
    pcol.push_back(p), ocol.push_back(q);
  }
  const long m = long(pairs.size());
  std::vector<long> rows;
  for (long i = 0; i < ev.peer.rows(); i++) {
    bool complete = true;
    for (long k = 0; k < m; k++) complete &= std::isfinite(ev.peer(i, pcol[size_t(k)])) && std::isfinite(ev.own(i, ocol[size_t(k)]));
    if (complete) rows.push_back(i);
  }
  const long needed = o.min_instances > 0 ? o.min_instances : 2 * (m + 1);
  if (m == 0 || long(rows.size()) < needed)
    return Status::FailedPrecondition("value map: " + std::to_string(rows.size()) + " complete shared instances, " +
                                      std::to_string(needed) + " needed");
  Eigen::MatrixXd x(long(rows.size()), m + 1), y(long(rows.size()), m);
  for (size_t r = 0; r < rows.size(); r++) {
    for (long k = 0; k < m; k++) {
      x(long(r), k) = ToU(ev.peer(rows[r], pcol[size_t(k)]), o.temperature);
      y(long(r), k) = ToU(ev.own(rows[r], ocol[size_t(k)]), o.temperature);
    }
    x(long(r), m) = 1;
  }
  Eigen::MatrixXd a = x.transpose() * x;
  const double lambda = o.ridge * a.diagonal().head(m).mean();
  a.diagonal().head(m).array() += lambda;  // the constant is not shrunk
  map.weights = a.ldlt().solve(x.transpose() * y).transpose();
  map.space = "membership^(1/T)";
  map.temperature = o.temperature;
  return map;
}

}  // namespace rmx::transfer
