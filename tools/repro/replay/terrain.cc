// The four hexapod scenarios (Table I) over DDS at the world's default difficulty, and the sweep of
// the difficulty in process, with the paper's options and with the learner's defaults.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "repro.h"
#include "sim/hexapod.h"

namespace rmx::repro {
namespace {

std::string Layout(const sim::Track& t) {
  std::string out;
  for (const auto& p : t.patches)
    out += std::string(out.empty() ? "" : " ") + sim::FabricName(p.fabric) + ":" + p.label;
  return out;
}

// The pair of a scenario and seed: the robots train on the supervisor's labels of their tracks; the
// test track is scored against the world's own labels (the paper's "manually created ground truth").
PairSpec Spec(const Settings& settings, const sim::Scenario& sc, int seed, double difficulty, Json options) {
  sim::TraverseOptions traverse;
  traverse.steps_per_patch = settings.steps_per_patch;
  traverse.difficulty = difficulty;
  PairSpec spec;
  spec.label = sc.name + " seed " + std::to_string(seed) + " difficulty " + Fixed(difficulty, 2);
  spec.options = std::move(options);
  spec.options["labels"] = "easy,hard";
  spec.target_seed = uint64_t(seed) * 1000 + 1;
  spec.source_seed = uint64_t(seed) * 1000 + 2;
  spec.target_data = sim::Traverse(sc.target, uint64_t(seed), traverse);
  spec.source_data = sim::Traverse(sc.source, uint64_t(seed), traverse);
  spec.test = sim::Traverse(sc.test, uint64_t(seed), traverse);
  spec.test.labels = sim::TrueLabels(sc.test, traverse);
  return spec;
}

void Say(const Settings& settings, const std::string& line) {
  if (settings.progress) settings.progress->Print(line);
  else std::fprintf(stderr, "%s\n", line.c_str());
}

// The DDS runs of one scenario at the default difficulty; the plot from seed 1.
Status RunScenario(const Settings& settings, const sim::Scenario& sc, ScenarioOutcome* o) {
  for (int seed = 1; seed <= settings.seeds; seed++) {
    PairSpec spec = Spec(settings, sc, seed, settings.difficulty, PaperOptions(settings.epochs));
    const std::string dir = settings.workdir + "/" + sc.name + "-" + std::to_string(seed);
    RMX_ASSIGN_OR_RETURN(PairResult r, RunPair(settings, spec, dir));
    char line[512];
    std::snprintf(line, sizeof line, "%s: before %.3f after %.3f (replica %.3f -> %.3f, checksum %s), naive %.3f, eps=0 %.3f",
                  spec.label.c_str(), r.before, r.after, r.replica_before, r.replica_after,
                  !settings.dds ? "not compared" : r.checksum == r.replica_checksum ? "equal" : "DIFFERS", r.naive,
                  r.no_delete);
    Say(settings, line);
    if (seed == 1) {
      std::error_code ec;
      std::filesystem::create_directories(settings.workdir + "/plots", ec);
      std::filesystem::create_directories(settings.out, ec);
      std::string lower = sc.name;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
      o->plot = "replay-" + lower + ".png";
      RMX_RETURN_IF_ERROR(PlotScenario(sc.name, sc.purpose, {spec.target_data, spec.source_data, spec.test},
                                       r.merged_predictions, settings.workdir + "/plots", settings.out + "/" + o->plot));
    }
    o->runs.push_back(std::move(r));
  }
  return Status::Ok();
}

// The sweep: per difficulty, in process, the paper's options and the learner's defaults.
Status SweepScenario(const Settings& settings, const sim::Scenario& sc, ScenarioOutcome* o) {
  for (double d : settings.sweep) {
    std::vector<double> before, after, dbefore, dafter;
    for (int seed = 1; seed <= settings.sweep_seeds; seed++) {
      if (settings.progress) settings.progress->Next(sc.name + " sweep d=" + Fixed(d, 2) + " seed " + std::to_string(seed));
      for (int defaults = 0; defaults < 2; defaults++) {
        PairSpec spec = Spec(settings, sc, seed, d, defaults ? Json::object() : PaperOptions(settings.epochs));
        spec.baselines = false;
        PairResult r;
        RMX_RETURN_IF_ERROR(RunInProcess(spec, &r).Annotate(spec.label));
        (defaults ? dbefore : before).push_back(r.replica_before);
        (defaults ? dafter : after).push_back(r.replica_after);
      }
    }
    o->sweep_before.push_back(before), o->sweep_after.push_back(after);
    o->sweep_defaults_before.push_back(dbefore), o->sweep_defaults_after.push_back(dafter);
    Say(settings, sc.name + " difficulty " + Fixed(d, 2) + ": paper's options " + MeanSd(before) + " -> " + MeanSd(after) +
                      ", defaults " + MeanSd(dbefore) + " -> " + MeanSd(dafter));
  }
  return Status::Ok();
}

}  // namespace

Json PaperOptions(int epochs) {
  // Szadkowski et al. 2020, §V, as rmx reads it (docs/results/replay.md): the defaults before rmx
  // made them fit many classes and real data.
  return {{"discriminator_hidden", "30,30,15"}, {"encoder_hidden", "30,30,15"}, {"latent", 2},
          {"epochs", epochs},                  {"generator_epochs", 0},         {"samples", 200},
          {"acceptance", 0.9},                 {"normalise", false},            {"gaussian_code", false},
          {"residual_noise", false},           {"scale_samples", false},        {"distill", false},
          {"reservoir", 0},                    {"consistent", false},           {"code_mixture", 0},
          {"adopt_classes", false},            {"balance", false},              {"whiten_code", true},
          {"batch_size", 8},                   {"epsilon", 0.1},                {"delta", 0.002},
          {"learning_rate", 0.001}};
}

Result<std::vector<ScenarioOutcome>> RunTerrain(const Settings& settings) {
  std::vector<ScenarioOutcome> out;
  for (const auto& name : settings.scenarios) {
    RMX_ASSIGN_OR_RETURN(sim::Scenario sc, sim::MakeScenario(name));
    ScenarioOutcome o;
    o.name = sc.name;
    o.purpose = sc.purpose;
    o.layout = "track 1: " + Layout(sc.target) + "; track 2: " + Layout(sc.source) + "; test: " + Layout(sc.test);
    RMX_RETURN_IF_ERROR(RunScenario(settings, sc, &o));
    RMX_RETURN_IF_ERROR(SweepScenario(settings, sc, &o));
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace rmx::repro
