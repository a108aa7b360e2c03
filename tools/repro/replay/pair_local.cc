// One target/source pair in process: the replica of what the daemons do (its merged model must
// seal to the daemon's checksum), and what they do not: the baselines and the joint model.
#include <algorithm>
#include <cmath>
#include <memory>

#include "core/model.h"
#include "learn/registry.h"
#include "learn/replay_learner.h"
#include "repro.h"

namespace rmx::repro {
namespace {

constexpr const char* kTarget = "robot-target";
constexpr const char* kSource = "robot-source";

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

// A target trained on its data, merged with a source trained on its, both with `options`.
Result<std::unique_ptr<learn::ReplayLearner>> Merged(const PairSpec& s, const Json& options) {
  RMX_ASSIGN_OR_RETURN(auto target, MakeLearner(s, kTarget, s.target_seed, options));
  RMX_ASSIGN_OR_RETURN(auto source, MakeLearner(s, kSource, s.source_seed, options));
  RMX_RETURN_IF_ERROR(target->Train(s.target_data));
  RMX_RETURN_IF_ERROR(source->Train(s.source_data));
  RMX_ASSIGN_OR_RETURN(core::Model peer, AsPublished(*source, kSource, s.learner, 1, nullptr));
  RMX_RETURN_IF_ERROR(target->Merge(peer, core::Mapping::Identity()).status());
  return target;
}

// The hexapod worlds' baselines: the naive merge, deletion off, and the paper's literal generator.
Status Baselines(const PairSpec& s, const learn::ReplayLearner& source, PairResult* r) {
  Json no_delete = s.options;
  no_delete["epsilon"] = 0.0;
  RMX_ASSIGN_OR_RETURN(auto nd, Merged(s, no_delete));
  r->no_delete = AccuracyOf(*nd, s.test);
  // Naive: a fresh learner retrained on its own data plus the source's extracted samples; replay of
  // its own past and deletion play no part.
  const core::Dataset extracted = source.Extract(s.target_seed * 7919 + 1);
  r->extracted = double(extracted.size());
  r->extract_distance = MedianNearest(extracted, s.source_data);
  core::Dataset both = s.target_data;
  both.context_ids.clear();
  core::Dataset ex = extracted;
  ex.context_ids.clear();
  RMX_RETURN_IF_ERROR(both.Append(ex));
  RMX_ASSIGN_OR_RETURN(auto naive, MakeLearner(s, kTarget, s.target_seed, s.options));
  RMX_RETURN_IF_ERROR(naive->Train(both));
  r->naive = AccuracyOf(*naive, s.test);
  Json literal = s.options;
  literal["whiten_code"] = false;
  RMX_ASSIGN_OR_RETURN(auto lit, Merged(s, literal));
  r->no_whiten = AccuracyOf(*lit, s.test);
  RMX_ASSIGN_OR_RETURN(auto literal_source, MakeLearner(s, kSource, s.source_seed, literal));
  RMX_RETURN_IF_ERROR(literal_source->Train(s.source_data));
  r->no_whiten_distance = MedianNearest(literal_source->Extract(s.target_seed * 7919 + 1), s.source_data);
  return Status::Ok();
}

}  // namespace

Status RunInProcess(const PairSpec& s, PairResult* r) {
  RMX_ASSIGN_OR_RETURN(auto target, MakeLearner(s, kTarget, s.target_seed, s.options));
  RMX_ASSIGN_OR_RETURN(auto source, MakeLearner(s, kSource, s.source_seed, s.options));
  RMX_RETURN_IF_ERROR(target->Train(s.target_data));
  RMX_RETURN_IF_ERROR(source->Train(s.source_data));
  r->before_predictions = Predictions(*target, s.test);
  r->replica_before = Accuracy(s.test.labels, r->before_predictions);
  r->source_only = AccuracyOf(*source, s.test);
  RMX_ASSIGN_OR_RETURN(core::Model peer, AsPublished(*source, kSource, s.learner, 1, nullptr));
  RMX_ASSIGN_OR_RETURN(learn::MergeReport report, target->Merge(peer, core::Mapping::Identity()));
  if (!report.changed) return Status::Internal("in-process merge changed nothing: " + report.summary);
  for (const auto& c : target->LastUpdate().classes) r->deleted += double(c.deleted);
  r->merged_predictions = Predictions(*target, s.test);
  r->replica_after = Accuracy(s.test.labels, r->merged_predictions);
  RMX_ASSIGN_OR_RETURN(core::Model merged, AsPublished(*target, kTarget, s.learner, 2, &report.provenance));
  r->model_bytes = long(merged.payload.size());
  r->replica_checksum = core::Seal(merged).checksum;
  if (s.baselines) RMX_RETURN_IF_ERROR(Baselines(s, *source, r));
  return Status::Ok();
}

Result<std::vector<std::string>> JointPredictions(const PairSpec& s) {
  RMX_ASSIGN_OR_RETURN(auto joint, MakeLearner(s, kTarget, s.target_seed, s.options));
  core::Dataset both = s.target_data;
  RMX_RETURN_IF_ERROR(both.Append(s.source_data));
  RMX_RETURN_IF_ERROR(joint->Train(both));
  return Predictions(*joint, s.test);
}

Result<TrainedPair> TrainPair(const PairSpec& s) {
  RMX_ASSIGN_OR_RETURN(auto target, MakeLearner(s, kTarget, s.target_seed, s.options));
  RMX_ASSIGN_OR_RETURN(auto source, MakeLearner(s, kSource, s.source_seed, s.options));
  RMX_RETURN_IF_ERROR(target->Train(s.target_data));
  RMX_RETURN_IF_ERROR(source->Train(s.source_data));
  TrainedPair t;
  RMX_ASSIGN_OR_RETURN(t.target, AsPublished(*target, kTarget, s.learner, 1, nullptr));
  RMX_ASSIGN_OR_RETURN(t.source, AsPublished(*source, kSource, s.learner, 1, nullptr));
  t.before = Predictions(*target, s.test);
  return t;
}

Result<std::vector<std::string>> MergeTrained(const PairSpec& s, const TrainedPair& trained, const Json& options) {
  RMX_ASSIGN_OR_RETURN(auto target, MakeLearner(s, kTarget, s.target_seed, options));
  RMX_RETURN_IF_ERROR(target->Restore(trained.target));
  RMX_RETURN_IF_ERROR(target->Merge(trained.source, core::Mapping::Identity()).status());
  return Predictions(*target, s.test);
}

Result<PairResult> RunPair(const Settings& settings, const PairSpec& spec, const std::string& workdir) {
  if (settings.progress) settings.progress->Next(spec.label);
  PairResult r;
  RMX_RETURN_IF_ERROR(RunInProcess(spec, &r).Annotate(spec.label + " in process"));
  if (settings.dds) {
    RMX_RETURN_IF_ERROR(RunOverDds(settings, spec, workdir, &r).Annotate(spec.label + " over DDS"));
  } else {
    r.before = r.after = NAN;
  }
  return r;
}

}  // namespace rmx::repro
