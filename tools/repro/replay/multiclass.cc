// A real multi-class data set split between two robots by class (each holds half of the classes),
// merged over DDS with the learner's default options; the joint model (one learner trained on both
// robots' data) as the reference; and the ablations of the options, in process.
#include <cstdio>

#include "repro.h"

namespace rmx::repro {
namespace {

void Say(const Settings& settings, const std::string& line) {
  if (settings.progress) settings.progress->Print(line);
  else std::fprintf(stderr, "%s\n", line.c_str());
}

PairSpec Spec(const MulticlassOutcome& o, const SplitSet& split, int seed, Json options) {
  PairSpec spec;
  spec.label = o.set.name + " seed " + std::to_string(seed);
  spec.learner = "classes";
  spec.domain = o.set.name;
  spec.dims = split.target.features;
  spec.options = std::move(options);
  spec.target_seed = uint64_t(seed) * 1000 + 1;
  spec.source_seed = uint64_t(seed) * 1000 + 2;
  spec.target_data = split.target;
  spec.source_data = split.source;
  spec.test = split.test;
  spec.baselines = false;
  return spec;
}

// Recall over the target's classes from per-class recalls (the daemon's eval reply) and supports.
double OwnRecall(const std::map<std::string, double>& recall, const SplitSet& split) {
  double hit = 0, n = 0;
  for (const auto& c : split.target_classes) {
    const double support = double(std::count(split.test.labels.begin(), split.test.labels.end(), c));
    auto it = recall.find(c);
    hit += support * (it == recall.end() ? 0.0 : it->second);
    n += support;
  }
  return n > 0 ? hit / n : NAN;
}

// The variants: each is the defaults with one change (docs/results/replay.md says why each).
std::vector<Ablation> Variants() {
  auto v = [](std::string name, std::string description, Json change, bool retrain = false) {
    Ablation a;
    a.name = std::move(name);
    a.description = std::move(description);
    a.options = std::move(change);
    a.retrain = retrain;
    return a;
  };
  return {
      v("defaults", "the learner's defaults", Json::object()),
      v("no reservoir", "replay own classes from their generators only (reservoir 0)", {{"reservoir", 0}}, true),
      v("reservoir kept", "the reservoir stays on the robot: peers get decoded samples only (share_reservoir off)",
        {{"share_reservoir", false}}),
      v("reservoir 50", "keep 50 real samples per class", {{"reservoir", 50}}, true),
      v("no distillation", "replayed samples train with hard targets (Alg. 1)", {{"distill", false}}),
      v("no residual noise", "decoded samples without the reconstruction residual", {{"residual_noise", false}}),
      v("uniform code", "codes ~ U[-1,1]^Z (Alg. 1) instead of N(0, I/3)", {{"gaussian_code", false}}),
      v("N = 200", "200 samples per class (the paper's N) instead of as many as the class's real ones",
        {{"scale_samples", false}}),
      v("acceptance 0.9", "decoded samples kept only where their discriminator exceeds 0.9 (the paper's)",
        {{"acceptance", 0.9}}),
      v("no normalisation", "nets on the raw features", {{"normalise", false}}, true),
      v("adopt classes", "a class new to the merge starts from the peer's networks", {{"adopt_classes", true}}),
      v("the paper's options", "every option as the paper (§V)", PaperOptions(10), true),
  };
}

Status RunAblations(const Settings& settings, MulticlassOutcome* o) {
  o->ablations = Variants();
  o->ablation_per_class = settings.ablation_per_class;
  for (int seed = 1; seed <= settings.ablation_seeds; seed++) {
    RMX_ASSIGN_OR_RETURN(SplitSet split, SplitByClass(o->set, uint64_t(seed), settings.ablation_per_class));
    PairSpec base = Spec(*o, split, seed, Json::object());
    if (settings.progress) settings.progress->Next(o->set.name + " ablations seed " + std::to_string(seed));
    RMX_ASSIGN_OR_RETURN(std::vector<std::string> joint, JointPredictions(base));
    RMX_ASSIGN_OR_RETURN(TrainedPair trained, TrainPair(base));
    for (auto& a : o->ablations) {
      PairSpec spec = base;
      spec.options = a.options;
      std::vector<std::string> before = trained.before, after;
      if (a.retrain) {
        RMX_ASSIGN_OR_RETURN(TrainedPair own, TrainPair(spec));
        before = own.before;
        RMX_ASSIGN_OR_RETURN(after, MergeTrained(spec, own, a.options));
      } else {
        RMX_ASSIGN_OR_RETURN(after, MergeTrained(spec, trained, a.options));
      }
      a.after.push_back(Accuracy(split.test.labels, after));
      a.own_before.push_back(Recall(split.test.labels, before, split.target_classes));
      a.own_after.push_back(Recall(split.test.labels, after, split.target_classes));
      a.joint.push_back(Accuracy(split.test.labels, joint));
      char line[256];
      std::snprintf(line, sizeof line, "  %s %s: after %.3f (joint %.3f), own recall %.3f -> %.3f", spec.label.c_str(),
                    a.name.c_str(), a.after.back(), a.joint.back(), a.own_before.back(), a.own_after.back());
      Say(settings, line);
    }
  }
  return Status::Ok();
}

Status RunSeeds(const Settings& settings, MulticlassOutcome* o, int index) {
  for (int seed = 1; seed <= settings.real_seeds; seed++) {
    RMX_ASSIGN_OR_RETURN(SplitSet split, SplitByClass(o->set, uint64_t(seed), settings.max_per_class));
    if (seed == 1) o->first = split;
    PairSpec spec = Spec(*o, split, seed, Json::object());
    if (settings.progress) settings.progress->Next(spec.label);
    PairResult r;
    // The replica (and its checksum check) for the first seed; the figures are the daemons'.
    if (seed == 1 || !settings.dds) RMX_RETURN_IF_ERROR(RunInProcess(spec, &r).Annotate(spec.label + " in process"));
    if (settings.dds) {
      const std::string dir = settings.workdir + "/real-" + std::to_string(index) + "-" + std::to_string(seed);
      RMX_RETURN_IF_ERROR(RunOverDds(settings, spec, dir, &r).Annotate(spec.label + " over DDS"));
    } else {
      r.before = r.replica_before, r.after = r.replica_after;
      for (const auto& c : split.classes) {
        r.recall_before[c] = Recall(split.test.labels, r.before_predictions, {c});
        r.recall_after[c] = Recall(split.test.labels, r.merged_predictions, {c});
      }
    }
    RMX_ASSIGN_OR_RETURN(std::vector<std::string> joint, JointPredictions(spec));
    char line[256];
    std::snprintf(line, sizeof line, "%s: before %.3f after %.3f, own recall %.3f -> %.3f, joint %.3f",
                  spec.label.c_str(), r.before, r.after, OwnRecall(r.recall_before, split),
                  OwnRecall(r.recall_after, split), Accuracy(split.test.labels, joint));
    Say(settings, line);
    o->joint.push_back(std::move(joint));
    o->truth.push_back(split.test.labels);
    o->target_classes.push_back(split.target_classes);
    o->runs.push_back(std::move(r));
  }
  return Status::Ok();
}

}  // namespace

double Recall(const std::vector<std::string>& truth, const std::vector<std::string>& predicted,
              const std::vector<std::string>& only) {
  long n = 0, hit = 0;
  for (size_t i = 0; i < truth.size(); i++) {
    if (!only.empty() && std::find(only.begin(), only.end(), truth[i]) == only.end()) continue;
    n++;
    hit += i < predicted.size() && predicted[i] == truth[i];
  }
  return n ? double(hit) / double(n) : NAN;
}

MulticlassOutcome RunMulticlass(const Settings& settings, const RealSet& set, int index) {
  MulticlassOutcome o;
  o.set = set;
  o.options = Json::object();
  o.status = RunSeeds(settings, &o, index);
  if (o.status.ok() && settings.ablations) o.status = RunAblations(settings, &o);
  if (o.status.ok()) o.status = PlotMulticlass(settings, &o);
  return o;
}

}  // namespace rmx::repro
