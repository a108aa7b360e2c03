#include "core/mapping.h"

#include <algorithm>
#include <cmath>

namespace rmx::core {

Eigen::VectorXd ValueMap::Apply(const std::vector<std::string>& peer_names, const Eigen::VectorXd& x) const {
  const long m = long(peer.size());
  Eigen::VectorXd out = Eigen::VectorXd::Constant(long(own.size()), NAN);
  if (empty() || weights.rows() != long(own.size()) || weights.cols() != m + 1 || temperature <= 0) return out;
  Eigen::VectorXd u(m + 1);
  for (long k = 0; k < m; k++) {
    const auto it = std::find(peer_names.begin(), peer_names.end(), peer[size_t(k)]);
    if (it == peer_names.end()) return out;
    const double v = x[long(it - peer_names.begin())];
    if (!std::isfinite(v)) return out;
    u[k] = std::pow(std::clamp(v, 0.0, 1.0), 1.0 / temperature);
  }
  u[m] = 1;
  const Eigen::VectorXd y = weights * u;
  for (long i = 0; i < out.size(); i++) out[i] = std::pow(std::clamp(y[i], 0.0, 1.0), temperature);
  return out;
}

}  // namespace rmx::core
