#include "mapping_methods.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rmx::daemon {
namespace {

using core::Json;

bool Has(const std::vector<std::string>& names, const std::string& n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

Result<double> FiniteField(const Json& body, const char* key) {
  auto it = body.find(key);
  if (it == body.end() || !it->is_number() || !std::isfinite(it->get<double>()))
    return Status::FailedPrecondition(std::string("undecodable proposal: no finite '") + key + "'");
  return it->get<double>();
}

}  // namespace

KappaEvidence PairCertainties(const std::vector<store::CertaintyRecord>& own, const std::string& own_learner,
                              const std::vector<store::CertaintyRecord>& peer) {
  KappaEvidence e;
  e.own_learner = own_learner;
  std::map<std::string, const store::CertaintyRecord*> mine;
  for (const auto& c : own)
    if (c.learner == own_learner) mine[c.context_id] = &c;
  std::map<std::string, long> shared;  // peer learner -> context ids in common
  for (const auto& c : peer)
    if (mine.count(c.context_id)) shared[c.learner]++;
  long best = 0;
  for (const auto& [learner, n] : shared)
    if (n > best) best = n, e.peer_learner = learner;
  for (const auto& c : peer) {
    if (c.learner != e.peer_learner) continue;
    auto it = mine.find(c.context_id);
    if (it == mine.end()) continue;
    e.pairs.push_back({it->second->prediction, it->second->certainty, c.prediction, c.certainty});
  }
  return e;
}

Result<core::Mapping> KappaProposal(const std::string& peer, const std::string& kind, uint64_t version,
                                    const KappaEvidence& evidence, double theta, uint64_t min_samples) {
  auto est = transfer::EstimateKappa(evidence.pairs, theta, min_samples);
  if (!est.ok())
    return Status::FailedPrecondition("no kappa with " + peer + " yet: " + est.status().message() +
                                      " (both robots must observe the same context ids: rmxctl observe)");
  return transfer::KappaMapping(peer, kind, version, *est, theta);
}

Json KappaBody(const core::Mapping& m) {
  Json scalars = Json::object();
  for (const auto& [k, v] : m.scalars) scalars[k] = v;
  return {{"method", "kappa"}, {"scalars", scalars}, {"samples", m.samples}};
}

Result<core::Mapping> KappaAnswer(const std::string& peer, const std::string& kind, uint64_t version,
                                  const Json& body, const KappaEvidence& evidence, uint64_t min_samples) {
  if (!body.is_object() || !body.contains("scalars") || !body["scalars"].is_object())
    return Status::FailedPrecondition("undecodable proposal: no scalars");
  const Json& s = body["scalars"];
  RMX_ASSIGN_OR_RETURN(double kappa, FiniteField(s, "kappa"));
  RMX_ASSIGN_OR_RETURN(double theta, FiniteField(s, "theta"));
  RMX_ASSIGN_OR_RETURN(double spread, FiniteField(s, "kappa_spread"));
  const double samples = body.contains("samples") && body["samples"].is_number() ? body["samples"].get<double>() : 0;
  if (!(samples >= 1)) return Status::FailedPrecondition("undecodable proposal: no samples");
  auto mine = transfer::EstimateKappa(evidence.pairs, theta, min_samples);
  if (!mine.ok()) return Status::FailedPrecondition("our evidence gives no kappa: " + mine.status().message());
  // Ours is the same relation seen from the other side: κ' = -κ. Both rest on (nearly) the same
  // pairs, so they differ only where one robot missed some of the other's scores.
  const double diff = std::abs(mine->kappa + kappa);
  const double se = std::sqrt(spread * spread / samples + mine->spread * mine->spread / double(mine->samples));
  const double tolerance = 3 * se + 1e-6 * std::max(1.0, std::abs(kappa));
  if (diff > tolerance)
    return Status::FailedPrecondition("our kappa " + Num(mine->kappa) + " from " + std::to_string(mine->samples) +
                                      " certain shared observations disagrees with the proposed " + Num(kappa) +
                                      " (as " + Num(-kappa) + " from our side; tolerance " + Num(tolerance) + ")");
  transfer::KappaEstimate agreed;
  agreed.kappa = -kappa;  // the proposer's figure is the agreed one, in our orientation
  agreed.spread = spread;
  agreed.samples = uint64_t(samples);
  return transfer::KappaMapping(peer, kind, version, agreed, theta);
}

Result<core::Mapping> NamesProposal(const std::string& peer, const std::string& kind, uint64_t version,
                                    const std::vector<std::string>& own_names,
                                    const std::vector<std::string>& peer_names,
                                    const std::map<std::string, std::string>& correspondence) {
  core::Mapping m;
  m.peer = peer;
  m.kind = kind;
  m.version = version;
  std::string unknown;
  for (const auto& [theirs, ours] : correspondence)
    if (!Has(own_names, ours)) unknown += " " + ours;
  if (!unknown.empty())
    return Status::FailedPrecondition("correspondence names what this robot's " + kind + " learner does not declare:" + unknown);
  for (const auto& p : peer_names) {
    if (auto it = correspondence.find(p); it != correspondence.end()) m.pairs[p] = it->second;
    else if (Has(own_names, p)) m.pairs[p] = p;
  }
  // A correspondence for a name the peer does not declare is proposed as it is: the peer refuses it.
  for (const auto& [theirs, ours] : correspondence) m.pairs[theirs] = ours;
  if (m.pairs.empty())
    return Status::FailedPrecondition("no name of " + peer + "'s " + kind + " learner corresponds to one of ours");
  m.samples = m.pairs.size();
  return m;
}

Json NamesBody(const core::Mapping& m) { return {{"method", "names"}, {"pairs", m.pairs}}; }

Result<core::Mapping> NamesAnswer(const std::string& peer, const std::string& kind, uint64_t version,
                                  const Json& body, const std::vector<std::string>& own_names,
                                  const std::vector<std::string>& peer_names) {
  if (!body.is_object() || !body.contains("pairs") || !body["pairs"].is_object())
    return Status::FailedPrecondition("undecodable proposal: no pairs");
  std::string ours_missing, theirs_missing;
  std::map<std::string, std::string> theirs_to_ours;
  for (const auto& [ours, theirs_json] : body["pairs"].items()) {
    if (!theirs_json.is_string()) return Status::FailedPrecondition("undecodable proposal: a pair is not a name");
    const std::string theirs = theirs_json.get<std::string>();
    if (!Has(own_names, ours)) ours_missing += " " + ours;
    if (!Has(peer_names, theirs)) theirs_missing += " " + theirs;
    theirs_to_ours.emplace(theirs, ours);  // std::map iterates our names in order: first wins
  }
  if (!ours_missing.empty() || !theirs_missing.empty()) {
    std::string why = "the mapping names what a robot does not declare:";
    if (!ours_missing.empty()) why += " we have no" + ours_missing + ";";
    if (!theirs_missing.empty()) why += " " + peer + " declared no" + theirs_missing + ";";
    why.pop_back();
    return Status::FailedPrecondition(why);
  }
  if (theirs_to_ours.empty()) return Status::FailedPrecondition("the proposal pairs nothing");
  core::Mapping m;
  m.peer = peer;
  m.kind = kind;
  m.version = version;
  m.pairs = std::move(theirs_to_ours);
  m.samples = m.pairs.size();
  return m;
}

}  // namespace rmx::daemon
