// Driving the two daemons: configs, property training, shared context and negotiation.
#include <chrono>

#include "repro.h"

namespace rmx::repro::kira {

using namespace std::chrono_literals;

Json RobotConfig(const Robot& r, const Json& object_learners, bool merge_auto) {
  Json domains = Json::object(), learners = Json::array();
  for (const auto& d : r.Domains()) {
    domains[d] = *sim::DomainDims(d);
    // HSV's hue is an angle (red lies at both ends of [0, 1)): one Gaussian per property, the short
    // way round the circle (Kira 2010 §3.1 uses one Gaussian to keep properties convex).
    Json options = {{"components", 1}};
    if (d == "color.hsv") options["circular"] = "h";
    learners.push_back({{"name", Robot::LearnerOf(d)}, {"kind", "property"}, {"domain", d}, {"options", options}});
  }
  std::vector<std::string> raw = RawCameraNames();
  if (r.laser) raw.insert(raw.end(), RawLaserNames().begin(), RawLaserNames().end());
  domains["raw"] = raw;
  for (const auto& l : object_learners) learners.push_back(l);
  return {{"robot_id", r.id}, {"domains", domains}, {"learners", learners},
          {"merge", {{"policy", merge_auto ? "auto" : "off"}}}, {"log_level", "info"}};
}

Json ObjectLearner(const std::string& name, const Robot& r, bool raw, const std::string& mode, const Json& merge_from,
                   const Json& options) {
  Json o = options;
  o["merge_mode"] = mode;
  Json l = {{"name", name}, {"kind", "object-svm"}, {"merge_from", merge_from}, {"options", o},
            {"mapping", raw ? "by_name" : "agreed"}};
  if (raw) {
    l["domain"] = "raw";
  } else {
    Json props = Json::array();
    for (const auto& d : r.Domains()) props.push_back(Robot::LearnerOf(d));
    l["inputs_from"] = props;
  }
  return l;
}

Status StartAndTrainProperties(tools::Team& t, const std::vector<std::pair<Robot, Json>>& robots,
                               const sim::World& w, uint64_t seed) {
  for (const auto& [r, config] : robots) RMX_RETURN_IF_ERROR(t.Start(config));
  for (const auto& [r, config] : robots) {
    // Each robot's own labelled sensing (its own noise), independent of its object instances.
    const uint64_t own_seed = seed * 1000 + (r.laser ? 2 : 1);
    RMX_ASSIGN_OR_RETURN(auto sets, PropertyTraining(r, w, own_seed));
    for (const auto& [learner, rows] : sets) {
      RMX_RETURN_IF_ERROR(t.Ingest(r.id, learner, rows).status());
      RMX_RETURN_IF_ERROR(t.Call(r.id, "train", {{"learner", learner}}, 120s).status());
    }
  }
  return Status::Ok();
}

namespace {

// How many of `peer`'s shared observations `robot` holds.
long HeldObservations(tools::Team& t, const std::string& robot, const std::string& peer) {
  auto m = t.Call(robot, "mappings");
  if (!m.ok()) return 0;
  for (const auto& p : (*m)["peer_observations"])
    if (p["peer"] == peer) return p["observations"].get<long>();
  return 0;
}

}  // namespace

Result<Json> ObserveAndNegotiate(tools::Team& t, const Robot& proposer, const core::Dataset& proposer_rows,
                                 const Robot& responder, const core::Dataset& responder_rows) {
  RMX_RETURN_IF_ERROR(t.Call(proposer.id, "observe", tools::DatasetArgs(proposer_rows), 120s).status());
  RMX_RETURN_IF_ERROR(t.Call(responder.id, "observe", tools::DatasetArgs(responder_rows), 120s).status());
  // Memberships are volatile samples: each side must hold all of the other's before the mapping
  // rests on them, or the evidence (and every figure after it) would depend on timing.
  const long n = proposer_rows.size();
  RMX_RETURN_IF_ERROR(t.WaitUntil(
      [&] { return HeldObservations(t, proposer.id, responder.id) >= n && HeldObservations(t, responder.id, proposer.id) >= n; },
      60s, "both robots to hold each other's " + std::to_string(n) + " shared observations"));
  RMX_ASSIGN_OR_RETURN(Json reply, t.Call(proposer.id, "negotiate", {{"peer", responder.id}, {"kind", "object-svm"}}, 60s));
  if (!reply.contains("mapping") || !reply["mapping"].contains("pairs"))
    return Status::FailedPrecondition("negotiation with " + responder.id + " gave no mapping: " + reply.dump());
  return reply["mapping"];
}

}  // namespace rmx::repro::kira
