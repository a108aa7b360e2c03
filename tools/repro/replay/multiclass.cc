// A real multi-class data set split between two robots by class (each holds half of the classes),
// merged over DDS with the learner's default options; the joint model (one learner trained on both
// robots' data) as the reference; and the ablations of the options, in process.
#include <cstdio>
#include <map>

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

// The variants, each the defaults with a change (docs/results/replay.md says what each tests). With
// the defaults every class's real samples fit in its reservoir, so nothing is decoded: the
// generator's options are measured without a reservoir (the generator alone).
std::vector<Ablation> Variants() {
  auto v = [](std::string name, std::string description, Json train, Json merge = Json::object()) {
    Ablation a;
    a.name = std::move(name);
    a.description = std::move(description);
    a.train = std::move(train);
    a.options = a.train;
    for (const auto& [k, x] : merge.items()) a.options[k] = x;
    return a;
  };
  const Json none = {{"reservoir", 0}};
  auto alone = [&](Json merge) {
    for (const auto& [k, x] : none.items()) merge[k] = x;
    return merge;
  };
  return {
      v("defaults", "the learner's defaults", Json::object()),
      v("reservoir kept", "the reservoir stays on the robot: peers get decoded samples only", Json::object(),
        {{"share_reservoir", false}}),
      v("reservoir 50", "50 real samples per class, decoded ones for the rest", {{"reservoir", 50}}),
      v("generator alone", "no reservoir: every replayed and extracted sample decoded", none),
      v("generator alone, no distillation", "decoded samples train with hard targets (Alg. 1)", none, alone({{"distill", false}})),
      v("generator alone, no residual noise", "decoded samples without the reconstruction residual", none,
        alone({{"residual_noise", false}})),
      v("generator alone, uniform code", "codes ~ U[-1,1]^Z (Alg. 1) instead of N(0, I/3)", none, alone({{"gaussian_code", false}})),
      v("generator alone, code mixture", "codes from an 8-Gaussian mixture fitted to each class's codes",
        {{"reservoir", 0}, {"code_mixture", 8}}),
      v("generator alone, N = 200", "200 samples per class (the paper's N), not as many as its real ones", none,
        alone({{"scale_samples", false}})),
      v("generator alone, acceptance 0.9", "decoded samples kept only where their discriminator exceeds 0.9 (the paper's)",
        none, alone({{"acceptance", 0.9}})),
      v("generator alone, no normalisation", "nets on the raw features", {{"reservoir", 0}, {"normalise", false}}),
      v("generator alone, adopt classes", "a class new to the merge starts from the peer's networks", none,
        alone({{"adopt_classes", true}})),
      v("the paper's options", "every option as the paper (§V)", PaperOptions(10)),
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
    std::map<std::string, TrainedPair> trained;  // by the options both robots trained with
    for (auto& a : o->ablations) {
      PairSpec spec = base;
      spec.options = a.train;
      if (!trained.count(a.train.dump())) {
        RMX_ASSIGN_OR_RETURN(trained[a.train.dump()], TrainPair(spec));
      }
      const TrainedPair& t = trained.at(a.train.dump());
      RMX_ASSIGN_OR_RETURN(std::vector<std::string> after, MergeTrained(spec, t, a.options));
      a.after.push_back(Accuracy(split.test.labels, after));
      a.own_before.push_back(Recall(split.test.labels, t.before, split.target_classes));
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
