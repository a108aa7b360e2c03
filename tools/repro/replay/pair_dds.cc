// One target/source pair over DDS: two rmxd processes, each sent its own data with `ingest`; the
// target's accuracy is taken with `eval` before the source trains and after the target merged the
// model the source published.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>

#include "repro.h"

namespace rmx::repro {
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kTarget = "robot-target";
constexpr const char* kSource = "robot-source";

Json RobotConfig(const PairSpec& s, bool target) {
  Json learner = {{"name", s.learner},
                  {"kind", "replay"},
                  {"domain", s.domain},
                  {"seed", target ? s.target_seed : s.source_seed},
                  {"options", s.options}};
  if (target) learner["merge_from"] = {kSource};
  return {{"robot_id", target ? kTarget : kSource},
          {"log_level", "info"},
          {"domains", {{s.domain, s.dims}}},
          {"learners", {learner}},
          // The source does not merge back; nothing trains unless told to; training publishes.
          {"merge", {{"policy", target ? "auto" : "off"}}},
          {"train", {{"auto", false}}},
          {"publish", {{"on_train", true}}}};
}

// Accuracy and per-class recall from the target daemon's `eval` reply.
Result<double> Eval(tools::Team& team, const PairSpec& s, std::map<std::string, double>* recall) {
  RMX_ASSIGN_OR_RETURN(Json e, team.Eval(kTarget, s.learner, s.test));
  if (!e.contains("accuracy")) return Status::Internal("eval reply without accuracy: " + e.dump());
  for (const auto& c : e.value("classes", Json::array()))
    if (c.value("support", 0L) > 0) (*recall)[c["label"].get<std::string>()] = c["recall"].get<double>();
  return e["accuracy"].get<double>();
}

uint64_t OwnVersion(tools::Team& team, const std::string& robot, const std::string& learner) {
  const Json m = team.Model(robot, robot, learner);
  return m.is_object() && m.contains("version") ? m["version"].get<uint64_t>() : 0;
}

// Waits until the target stored a version above `before` whose provenance lists the source; its
// `show` reply then.
Result<Json> AwaitMerge(tools::Team& team, const PairSpec& s, uint64_t before) {
  Json show;
  auto merged = [&] {
    if (OwnVersion(team, kTarget, s.learner) <= before) return false;
    auto reply = team.Call(kTarget, "show", {{"model", s.learner}}, std::chrono::milliseconds(5000));
    if (!reply.ok() || !reply->contains("provenance")) return false;
    for (const auto& src : (*reply)["provenance"]["sources"])
      if (src["owner"] == kSource) {
        show = *reply;
        return true;
      }
    return false;
  };
  Status waited = team.WaitUntil(merged, std::chrono::seconds(600), "the target to merge the source's model");
  if (!waited.ok()) return Status::Timeout(waited.message() + "; target log:\n" + team.Log(kTarget));
  return show;
}

// The daemon's dataset argument in batches small enough for one command each.
Status IngestAll(tools::Team& team, const std::string& robot, const std::string& learner, const core::Dataset& rows) {
  constexpr long kBatch = 2000;
  for (long b = 0; b < rows.size(); b += kBatch)
    RMX_RETURN_IF_ERROR(team.Ingest(robot, learner, rows.Slice(b, std::min(rows.size(), b + kBatch))).status());
  return Status::Ok();
}

}  // namespace

Status RunOverDds(const Settings& settings, const PairSpec& s, const std::string& workdir, PairResult* r) {
  std::error_code ec;
  std::filesystem::remove_all(workdir, ec);  // fresh stores
  RMX_ASSIGN_OR_RETURN(std::unique_ptr<tools::Team> team, tools::Team::Create(settings.domain, workdir));
  RMX_RETURN_IF_ERROR(team->Start(RobotConfig(s, true)));
  RMX_RETURN_IF_ERROR(team->Start(RobotConfig(s, false)));
  RMX_RETURN_IF_ERROR(IngestAll(*team, kTarget, s.learner, s.target_data));
  RMX_RETURN_IF_ERROR(IngestAll(*team, kSource, s.learner, s.source_data));
  const auto long_call = std::chrono::milliseconds(600000);  // training many classes takes a while

  RMX_RETURN_IF_ERROR(team->Call(kTarget, "train", {{"learner", s.learner}}, long_call).status());
  r->version_before = OwnVersion(*team, kTarget, s.learner);
  RMX_ASSIGN_OR_RETURN(r->before, Eval(*team, s, &r->recall_before));

  const auto t0 = Clock::now();
  RMX_RETURN_IF_ERROR(team->Call(kSource, "train", {{"learner", s.learner}}, long_call).status());  // publishes v1
  RMX_ASSIGN_OR_RETURN(Json show, AwaitMerge(*team, s, r->version_before));
  r->merge_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r->version_after = show["version"].get<uint64_t>();
  r->checksum = show["checksum"].get<std::string>();
  for (const auto& src : show["provenance"]["sources"])
    r->provenance += (r->provenance.empty() ? "" : ", ") + src["owner"].get<std::string>() + "/" +
                     src["learner"].get<std::string>() + "@" + std::to_string(src["version"].get<uint64_t>()) + " (" +
                     src["mapping"].get<std::string>() + ")";
  RMX_ASSIGN_OR_RETURN(r->after, Eval(*team, s, &r->recall_after));
  RMX_RETURN_IF_ERROR(team->Stop(kSource));
  RMX_RETURN_IF_ERROR(team->Stop(kTarget));
  return Status::Ok();
}

}  // namespace rmx::repro
