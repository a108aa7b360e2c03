#include "learn/q_reuse_learner.h"

namespace rmx::learn {

double SarsaLambda::Update(Cmac& cmac, const std::vector<long>& rows, int action, double q, double reward,
                           double q_next, bool terminal) {
  const uint64_t actions = uint64_t(cmac.Actions());
  for (long r : rows)
    if (r >= 0) traces_[uint64_t(r) * actions + uint64_t(action)] = 1.0;  // replacing trace
  const double delta = reward + (terminal ? 0.0 : gamma_ * q_next) - q;
  const double step = alpha_ / cmac.Tilings() * delta;
  const double decay = gamma_ * lambda_;
  // Each weight changes independently, so the map's iteration order does not affect the result.
  for (auto it = traces_.begin(); it != traces_.end();) {
    cmac.Weight(long(it->first / actions), int(it->first % actions)) += step * it->second;
    it->second *= decay;
    it = it->second < kMinTrace ? traces_.erase(it) : std::next(it);
  }
  return delta;
}

}  // namespace rmx::learn
