#include "sim/ceiling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace rmx::sim {
namespace {

constexpr double kEdge = 1e-9;  // a value this close to a clamp bound was clamped there

// ln Φ(z), finite far in the lower tail.
double LogNormalCdf(double z) { return std::log(std::max(0.5 * std::erfc(-z / std::sqrt(2.0)), 1e-300)); }

// ln p(x) for x = clamp(mu + sd·z, lo, hi), z ~ N(0,1): a point mass at each bound, a density inside.
double LogLikelihood(double x, double mu, double sd, double lo, double hi) {
  sd = std::max(sd, 1e-6);
  if (x <= lo + kEdge) return LogNormalCdf((lo - mu) / sd);
  if (x >= hi - kEdge) return LogNormalCdf((mu - hi) / sd);
  const double z = (x - mu) / sd;
  return -0.5 * z * z - std::log(sd * std::sqrt(2 * M_PI));
}

// The inverse of the sensor's RGB -> HSV (h a fraction of a turn).
Eigen::Vector3d HsvToRgb(const Eigen::VectorXd& hsv) {
  const double v = hsv[2], s = hsv[1];
  if (s <= 0) return {v, v, v};
  double h = std::fmod(hsv[0], 1.0) * 6;
  if (h < 0) h += 6;
  const int i = std::min(int(h), 5);
  const double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

// ln p(values of one domain | object o shows view v).
double DomainLogLikelihood(const Sensor& s, const DomainInfo& d, const Eigen::VectorXd& x, const Object& o, int v) {
  const SensorProfile& p = s.profile();
  double ll = 0;
  if (d.aspect == Aspect::kColor) {
    const Eigen::Vector3d rgb = p.color_space == "hsv" ? HsvToRgb(x) : Eigen::Vector3d(x);
    const Eigen::Vector3d mu = s.CameraMean(o, v);
    for (int c = 0; c < 3; c++) ll += LogLikelihood(rgb[c], mu[c], p.color_noise, 0, 1);
    return ll;
  }
  const double sd = d.laser ? p.laser_noise : p.texture_noise;
  const Eigen::VectorXd& mu = o.Seen(d.aspect, v);
  for (long i = 0; i < x.size(); i++) ll += LogLikelihood(x[i], mu[i], sd, 0, INFINITY);
  return ll;
}

double LogSumExp(const std::vector<double>& terms) {
  const double top = *std::max_element(terms.begin(), terms.end());
  if (!std::isfinite(top)) return top;
  double sum = 0;
  for (double t : terms) sum += std::exp(t - top);
  return top + std::log(sum);
}

}  // namespace

Result<std::vector<int>> MostLikelyObjects(const Sensor& sensor, const std::vector<Reading>& readings,
                                           const std::vector<std::string>& domains) {
  std::vector<const DomainInfo*> infos;
  const std::vector<std::string> sensed = sensor.profile().SensedDomains();
  for (const auto& name : domains) {
    const DomainInfo* d = FindDomain(name);
    if (!d || std::find(sensed.begin(), sensed.end(), name) == sensed.end())
      return Status::InvalidArgument("sensor '" + sensor.profile().name + "' does not sense domain '" + name + "'");
    infos.push_back(d);
  }
  const World& w = sensor.world();
  std::vector<int> out;
  out.reserve(readings.size());
  for (const Reading& r : readings) {
    std::vector<const Eigen::VectorXd*> values;
    for (const DomainInfo* d : infos) {
      const auto it = r.values.find(d->name);
      if (it == r.values.end())
        return Status::InvalidArgument("reading " + r.context_id + " has no value in domain '" + d->name + "'");
      values.push_back(it->second.allFinite() ? &it->second : nullptr);
    }
    int best = -1;
    double best_ll = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < w.size(); i++) {
      const Object& o = w.object(i);
      // ln Σ_v p(x | o, v) / V, the sides equally likely.
      std::vector<double> per_view(size_t(o.ViewCount()), 0.0);
      for (int v = 0; v < o.ViewCount(); v++)
        for (size_t k = 0; k < infos.size(); k++)
          if (values[k]) per_view[size_t(v)] += DomainLogLikelihood(sensor, *infos[k], *values[k], o, v);
      const double ll = LogSumExp(per_view) - std::log(double(per_view.size()));
      if (ll > best_ll) best_ll = ll, best = i;
    }
    out.push_back(best);
  }
  return out;
}

Ceiling PropertyCombinationCeiling(const World& world, const std::vector<Aspect>& aspects) {
  const int n = world.size();
  // combination -> each object's share of its sides that show it
  std::map<std::vector<std::string>, std::vector<double>> mass;
  for (int i = 0; i < n; i++) {
    const Object& o = world.object(i);
    for (int v = 0; v < o.ViewCount(); v++) {
      std::vector<std::string> key;
      for (Aspect a : aspects) key.push_back(o.ViewProperty(a, v));
      auto& m = mass.emplace(key, std::vector<double>(size_t(n), 0.0)).first->second;
      m[size_t(i)] += 1.0 / o.ViewCount();
    }
  }
  std::vector<double> hit(size_t(n), 0.0), named(size_t(n), 0.0);
  for (const auto& [key, m] : mass) {
    const size_t best = size_t(std::max_element(m.begin(), m.end()) - m.begin());
    hit[best] += m[best];
    for (double x : m) named[best] += x;
  }
  Ceiling c;
  for (int i = 0; i < n; i++) {
    c.recall += hit[size_t(i)] / n;
    c.precision += (named[size_t(i)] > 0 ? hit[size_t(i)] / named[size_t(i)] : 0.0) / n;
  }
  return c;
}

}  // namespace rmx::sim
