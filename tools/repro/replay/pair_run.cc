// One target/source pair: two rmxd processes over DDS, then the same steps in process (the replica,
// which must seal to the same checksum, and the baselines the daemons do not run).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <numeric>

#include "core/model.h"
#include "learn/registry.h"
#include "learn/replay_learner.h"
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

std::map<std::string, core::OptionValue> Options(const Json& j) {
  std::map<std::string, core::OptionValue> out;
  for (const auto& [k, v] : j.items()) {
    if (v.is_boolean()) out[k] = v.get<bool>();
    else if (v.is_number_integer()) out[k] = v.get<int64_t>();
    else if (v.is_number()) out[k] = v.get<double>();
    else out[k] = v.get<std::string>();
  }
  return out;
}

Result<std::unique_ptr<learn::ReplayLearner>> MakeLearner(const PairSpec& s, const std::string& robot, uint64_t seed,
                                                          const Json& options) {
  static const learn::Registry registry = [] {
    learn::Registry r;
    learn::RegisterBuiltinKinds(r);
    return r;
  }();
  learn::LearnerContext ctx{robot, s.learner, s.domain, s.dims, seed};
  RMX_ASSIGN_OR_RETURN(std::unique_ptr<learn::Learner> l, registry.Create("replay", ctx, Options(options)));
  return std::unique_ptr<learn::ReplayLearner>(static_cast<learn::ReplayLearner*>(l.release()));
}

std::vector<std::string> Predictions(const learn::Learner& l, const core::Dataset& d) {
  std::vector<std::string> out(size_t(d.size()));
  for (long i = 0; i < d.size(); i++) {
    auto p = l.Predict(core::Observation{"", d.features, d.x.row(i).transpose()});
    if (p.ok()) out[size_t(i)] = p->label;
  }
  return out;
}

double AccuracyOf(const learn::Learner& l, const core::Dataset& d) { return Accuracy(d.labels, Predictions(l, d)); }

// The model as the daemon hands it to peers: owner, learner and version filled in.
Result<core::Model> AsPublished(const learn::Learner& l, const std::string& owner, const std::string& learner,
                                uint64_t version, const core::Provenance* provenance) {
  RMX_ASSIGN_OR_RETURN(core::Model m, l.Snapshot());
  m.owner = owner;
  m.learner = learner;
  m.version = version;
  if (provenance) m.provenance = *provenance;
  return m;
}

// The median over the rows of `extracted` of the distance to the nearest row of `data` with the
// same label (NaN when nothing was extracted).
double MedianNearest(const core::Dataset& extracted, const core::Dataset& data) {
  std::vector<double> nearest;
  for (long i = 0; i < extracted.size(); i++) {
    double best = INFINITY;
    for (long k = 0; k < data.size(); k++)
      if (data.labels[size_t(k)] == extracted.labels[size_t(i)])
        best = std::min(best, (data.x.row(k) - extracted.x.row(i)).norm());
    nearest.push_back(best);
  }
  if (nearest.empty()) return NAN;
  std::nth_element(nearest.begin(), nearest.begin() + long(nearest.size() / 2), nearest.end());
  return nearest[nearest.size() / 2];
}

Status InProcess(const PairSpec& s, PairResult* r) {
  RMX_ASSIGN_OR_RETURN(auto target, MakeLearner(s, kTarget, s.target_seed, s.options));
  RMX_ASSIGN_OR_RETURN(auto source, MakeLearner(s, kSource, s.source_seed, s.options));
  RMX_RETURN_IF_ERROR(target->Train(s.target_data));
  RMX_RETURN_IF_ERROR(source->Train(s.source_data));
  r->replica_before = AccuracyOf(*target, s.test);
  r->source_only = AccuracyOf(*source, s.test);
  RMX_ASSIGN_OR_RETURN(core::Model peer, AsPublished(*source, kSource, s.learner, 1, nullptr));

  // The ablation first, from an identical target (the first UPDATE replays nothing, so epsilon
  // does not matter until the merge).
  Json no_delete_options = s.options;
  no_delete_options["epsilon"] = 0.0;
  RMX_ASSIGN_OR_RETURN(auto no_delete, MakeLearner(s, kTarget, s.target_seed, no_delete_options));
  RMX_RETURN_IF_ERROR(no_delete->Train(s.target_data));
  RMX_RETURN_IF_ERROR(no_delete->Merge(peer, core::Mapping::Identity()).status());
  r->no_delete = AccuracyOf(*no_delete, s.test);

  RMX_ASSIGN_OR_RETURN(learn::MergeReport report, target->Merge(peer, core::Mapping::Identity()));
  if (!report.changed) return Status::Internal("in-process merge changed nothing: " + report.summary);
  for (const auto& c : target->LastUpdate().classes) r->deleted += double(c.deleted);
  r->merged_predictions = Predictions(*target, s.test);
  r->replica_after = Accuracy(s.test.labels, r->merged_predictions);
  RMX_ASSIGN_OR_RETURN(core::Model merged, AsPublished(*target, kTarget, s.learner, 2, &report.provenance));
  r->replica_checksum = core::Seal(merged).checksum;

  // Naive: a fresh learner retrained on its own data plus the source's extracted samples; replay of
  // its own past and deletion play no part.
  const core::Dataset extracted = source->Extract(s.target_seed * 7919 + 1);
  r->extracted = double(extracted.size());
  r->extract_distance = MedianNearest(extracted, s.source_data);
  core::Dataset both = s.target_data;
  both.context_ids.clear();
  core::Dataset ex = extracted;
  RMX_RETURN_IF_ERROR(both.Append(ex));
  RMX_ASSIGN_OR_RETURN(auto naive, MakeLearner(s, kTarget, s.target_seed, s.options));
  RMX_RETURN_IF_ERROR(naive->Train(both));
  r->naive = AccuracyOf(*naive, s.test);

  Json literal = s.options;
  literal["whiten_code"] = false;
  RMX_ASSIGN_OR_RETURN(auto literal_target, MakeLearner(s, kTarget, s.target_seed, literal));
  RMX_ASSIGN_OR_RETURN(auto literal_source, MakeLearner(s, kSource, s.source_seed, literal));
  RMX_RETURN_IF_ERROR(literal_target->Train(s.target_data));
  RMX_RETURN_IF_ERROR(literal_source->Train(s.source_data));
  RMX_ASSIGN_OR_RETURN(core::Model literal_peer, AsPublished(*literal_source, kSource, s.learner, 1, nullptr));
  RMX_RETURN_IF_ERROR(literal_target->Merge(literal_peer, core::Mapping::Identity()).status());
  r->no_whiten = AccuracyOf(*literal_target, s.test);
  r->no_whiten_distance = MedianNearest(literal_source->Extract(s.target_seed * 7919 + 1), s.source_data);
  return Status::Ok();
}

Result<double> EvalAccuracy(tools::Team& team, const std::string& robot, const PairSpec& s) {
  RMX_ASSIGN_OR_RETURN(Json e, team.Eval(robot, s.learner, s.test));
  if (!e.contains("accuracy")) return Status::Internal("eval reply without accuracy: " + e.dump());
  return e["accuracy"].get<double>();
}

uint64_t OwnVersion(tools::Team& team, const std::string& robot, const std::string& learner) {
  const Json m = team.Model(robot, robot, learner);
  return m.is_object() && m.contains("version") ? m["version"].get<uint64_t>() : 0;
}

Status OverDds(const Settings& settings, const PairSpec& s, const std::string& workdir, PairResult* r) {
  std::error_code ec;
  std::filesystem::remove_all(workdir, ec);  // fresh stores
  RMX_ASSIGN_OR_RETURN(std::unique_ptr<tools::Team> team, tools::Team::Create(settings.domain, workdir));
  RMX_RETURN_IF_ERROR(team->Start(RobotConfig(s, true)));
  RMX_RETURN_IF_ERROR(team->Start(RobotConfig(s, false)));
  RMX_RETURN_IF_ERROR(team->Ingest(kTarget, s.learner, s.target_data).status());
  RMX_RETURN_IF_ERROR(team->Ingest(kSource, s.learner, s.source_data).status());

  RMX_RETURN_IF_ERROR(team->Call(kTarget, "train", {{"learner", s.learner}}).status());
  r->version_before = OwnVersion(*team, kTarget, s.learner);
  RMX_ASSIGN_OR_RETURN(r->before, EvalAccuracy(*team, kTarget, s));

  const auto t0 = Clock::now();
  RMX_RETURN_IF_ERROR(team->Call(kSource, "train", {{"learner", s.learner}}).status());  // publishes v1
  Json show;
  auto merged = [&] {
    if (OwnVersion(*team, kTarget, s.learner) <= r->version_before) return false;
    auto reply = team->Call(kTarget, "show", {{"model", s.learner}}, std::chrono::milliseconds(5000));
    if (!reply.ok() || !reply->contains("provenance")) return false;
    for (const auto& src : (*reply)["provenance"]["sources"])
      if (src["owner"] == kSource) {
        show = *reply;
        return true;
      }
    return false;
  };
  Status waited = team->WaitUntil(merged, std::chrono::seconds(180), "the target to merge the source's model");
  if (!waited.ok()) return Status::Timeout(waited.message() + "; target log:\n" + team->Log(kTarget));
  r->merge_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r->version_after = show["version"].get<uint64_t>();
  r->checksum = show["checksum"].get<std::string>();
  for (const auto& src : show["provenance"]["sources"])
    r->provenance += (r->provenance.empty() ? "" : ", ") + src["owner"].get<std::string>() + "/" +
                     src["learner"].get<std::string>() + "@" + std::to_string(src["version"].get<uint64_t>()) + " (" +
                     src["mapping"].get<std::string>() + ")";
  RMX_ASSIGN_OR_RETURN(r->after, EvalAccuracy(*team, kTarget, s));
  RMX_RETURN_IF_ERROR(team->Stop(kSource));
  RMX_RETURN_IF_ERROR(team->Stop(kTarget));
  return Status::Ok();
}

}  // namespace

Result<PairResult> RunPair(const Settings& settings, const PairSpec& spec, const std::string& workdir) {
  if (settings.progress) settings.progress->Next(spec.label);
  PairResult r;
  RMX_RETURN_IF_ERROR(InProcess(spec, &r).Annotate(spec.label + " in process"));
  if (settings.dds) {
    RMX_RETURN_IF_ERROR(OverDds(settings, spec, workdir, &r).Annotate(spec.label + " over DDS"));
  } else {
    r.before = r.after = NAN;
  }
  return r;
}

Result<double> JointAccuracy(const PairSpec& s) {
  RMX_ASSIGN_OR_RETURN(auto joint, MakeLearner(s, kTarget, s.target_seed, s.options));
  core::Dataset both = s.target_data;
  RMX_RETURN_IF_ERROR(both.Append(s.source_data));
  RMX_RETURN_IF_ERROR(joint->Train(both));
  return AccuracyOf(*joint, s.test);
}

Summary Summarise(const std::vector<double>& v) {
  Summary s;
  s.n = int(v.size());
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / double(v.size() - 1)) : 0.0;
  return s;
}

double Accuracy(const std::vector<std::string>& truth, const std::vector<std::string>& predicted) {
  long right = 0;
  for (size_t i = 0; i < truth.size(); i++) right += i < predicted.size() && truth[i] == predicted[i];
  return truth.empty() ? 0.0 : double(right) / double(truth.size());
}

std::string Fixed(double v, int digits) {
  if (std::isnan(v)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

Status Shell(const std::string& command) {
  const int rc = std::system(command.c_str());
  if (rc != 0) return Status::Io("'" + command + "' failed with status " + std::to_string(rc));
  return Status::Ok();
}

}  // namespace rmx::repro
