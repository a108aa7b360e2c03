// docs/results/replay.json: every figure of replay.md's tables, per seed.
#include "repro.h"

namespace rmx::repro {
namespace {

void AddTerrain(const Settings& settings, const std::vector<ScenarioOutcome>& terrain, tools::ResultsJson* j) {
  for (const auto& o : terrain) {
    const auto paper = TableI().count(o.name) ? TableI().at(o.name) : std::pair<double, double>(NAN, NAN);
    const Json at = {{"difficulty", settings.difficulty}, {"options", "paper"}, {"unit", "accuracy"}};
    j->Add("Table I", o.name + " before merging (DDS)", Collect(o.runs, [](const PairResult& r) { return r.before; }), paper.first, at);
    j->Add("Table I", o.name + " after merging (DDS)", Collect(o.runs, [](const PairResult& r) { return r.after; }), paper.second, at);
    j->Add("Table I", o.name + " naive baseline", Collect(o.runs, [](const PairResult& r) { return r.naive; }), NAN, at);
    j->Add("Table I", o.name + " UPDATE with epsilon 0", Collect(o.runs, [](const PairResult& r) { return r.no_delete; }), NAN, at);
    j->Add("Table I", o.name + " source model alone", Collect(o.runs, [](const PairResult& r) { return r.source_only; }), NAN, at);
    j->Add("extraction", o.name + " literal generator, after merging", Collect(o.runs, [](const PairResult& r) { return r.no_whiten; }), NAN, at);
    for (size_t k = 0; k < o.sweep_before.size(); k++) {
      const double d = settings.sweep[k];
      const std::string c = o.name + " difficulty " + Fixed(d, 2);
      j->Add("difficulty sweep", c + " before, paper's options", o.sweep_before[k], paper.first, {{"difficulty", d}});
      j->Add("difficulty sweep", c + " after, paper's options", o.sweep_after[k], paper.second, {{"difficulty", d}});
      j->Add("difficulty sweep", c + " before, defaults", o.sweep_defaults_before[k], paper.first, {{"difficulty", d}});
      j->Add("difficulty sweep", c + " after, defaults", o.sweep_defaults_after[k], paper.second, {{"difficulty", d}});
    }
  }
}

void AddReal(const std::vector<MulticlassOutcome>& real, tools::ResultsJson* j) {
  for (const auto& o : real) {
    if (!o.status.ok() || o.runs.empty()) continue;
    const SeedFigures f = FiguresOf(o);
    const std::string t = o.set.name;
    const Json at = {{"classes", o.first.classes.size()}, {"source", o.set.source}};
    j->Add(t, "before merging (DDS)", f.before, NAN, at);
    j->Add(t, "after merging (DDS)", f.after, NAN, at);
    j->Add(t, "joint model", f.joint, NAN, at);
    j->Add(t, "after / joint", f.ratio, NAN, {{"bar", 0.95}});
    j->Add(t, "target's recall on its own classes before (DDS)", f.own_before, NAN, at);
    j->Add(t, "target's recall on its own classes after (DDS)", f.own_after, NAN, at);
    j->Add(t, "target's loss of recall on its own classes", f.loss, NAN, {{"bar", 0.02}});
    j->Add(t, "joint model's recall on the target's classes", f.joint_own, NAN, at);
    for (const auto& a : o.ablations) {
      std::vector<double> ratio, loss;
      for (size_t i = 0; i < a.after.size(); i++) ratio.push_back(a.after[i] / a.joint[i]);
      for (size_t i = 0; i < a.after.size(); i++) loss.push_back(a.own_before[i] - a.own_after[i]);
      const Json ab = {{"train", a.train}, {"merge", a.options}, {"per_class", o.ablation_per_class}};
      j->Add(t + " ablations", a.name + ": after merging", a.after, NAN, ab);
      j->Add(t + " ablations", a.name + ": after / joint", ratio, NAN, ab);
      j->Add(t + " ablations", a.name + ": own-class loss", loss, NAN, ab);
    }
  }
}

}  // namespace

tools::ResultsJson ResultsOf(const Settings& settings, const std::vector<ScenarioOutcome>& terrain,
                             const std::vector<MulticlassOutcome>& real, double seconds) {
  tools::ResultsJson j("replay", "Szadkowski, Pragr and Faigl 2020, Transfer of Inter-Robotic Inductive Classifier",
                       settings.command_line, seconds);
  j.Set("generated", Today());
  j.Set("dds", settings.dds);
  AddTerrain(settings, terrain, &j);
  AddReal(real, &j);
  return j;
}

}  // namespace rmx::repro
