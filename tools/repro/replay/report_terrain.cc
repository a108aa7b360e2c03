// The hexapod worlds' part of docs/results/replay.md: Table I beside the paper's, the difficulty
// sweep, per seed, what EXTRACT draws, the scenarios and Fig. 4.
#include <cmath>
#include <sstream>

#include "repro.h"
#include "sim/hexapod.h"

namespace rmx::repro {

// Szadkowski et al. 2020, Table I: accuracy on the test track without (F^t) and with (F^t') transfer.
const std::map<std::string, std::pair<double, double>>& TableI() {
  static const std::map<std::string, std::pair<double, double>> t = {
      {"ADD", {0.88, 1.00}}, {"EXP", {0.46, 0.87}}, {"INC", {0.39, 0.76}}, {"SEP", {0.57, 0.78}}};
  return t;
}

namespace {

std::pair<double, double> Paper(const std::string& name) {
  return TableI().count(name) ? TableI().at(name) : std::pair<double, double>(NAN, NAN);
}

std::string TableOne(const Settings& settings, const std::vector<ScenarioOutcome>& terrain) {
  std::ostringstream md;
  md << "## Table I: accuracy on the test track\n\n"
     << "The paper's options (§V), world difficulty " << Fixed(settings.difficulty, 2) << " (below), mean ± sd over "
     << settings.seeds << " seeds, over DDS. Scored against the world's labels of the test track (the paper's "
     << "\"manually created ground truth\"); the robots trained on their supervisor's labels.\n\n"
     << "| scenario | paper, without transfer F^t | **measured before merging** (DDS) | paper, with transfer F^t' "
        "| **measured after merging** (DDS) | naive baseline | UPDATE with ε = 0 | source model alone | replica "
        "checksum = daemon's |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& o : terrain) {
    long same = 0;
    for (const auto& r : o.runs) same += r.checksum == r.replica_checksum;
    md << "| " << o.name << " | " << Fixed(Paper(o.name).first) << " | "
       << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.before; })) << " | " << Fixed(Paper(o.name).second)
       << " | " << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.after; })) << " | "
       << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.naive; })) << " | "
       << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.no_delete; })) << " | "
       << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.source_only; })) << " | "
       << (settings.dds ? std::to_string(same) + "/" + std::to_string(o.runs.size()) : "not run") << " |\n";
  }
  return md.str() + "\n";
}

// Which difficulty of the sweep gives "before" figures in the paper's range: per d, the largest
// distance of the mean before-merging accuracy from the paper's over EXP, INC and SEP (ADD's is set
// by the test track's composition).
std::string Calibration(const Settings& settings, const std::vector<ScenarioOutcome>& terrain) {
  std::ostringstream md;
  md << "Largest distance of \"before\" from the paper's over EXP, INC and SEP, per d:";
  double first_within = NAN;
  for (size_t k = 0; k < settings.sweep.size(); k++) {
    double worst = 0;
    for (const auto& o : terrain)
      if (o.name != "ADD" && k < o.sweep_before.size())
        worst = std::max(worst, std::fabs(Summarise(o.sweep_before[k]).mean - Paper(o.name).first));
    md << (k ? "," : "") << " " << Fixed(settings.sweep[k], 1) << ": " << Fixed(worst, 2);
    if (std::isnan(first_within) && worst <= 0.15) first_within = settings.sweep[k];
  }
  md << ". The smallest d within 0.15 is " << (std::isnan(first_within) ? std::string("none") : Fixed(first_within, 1))
     << "; Table I uses d = " << Fixed(settings.difficulty, 1) << ".\n";
  return md.str();
}

std::string Sweep(const Settings& settings, const std::vector<ScenarioOutcome>& terrain) {
  std::ostringstream md;
  md << "### Against the world's difficulty\n\n"
     << "Difficulty d scales what a real walk adds to the clean simulated one (lib/sim/hexapod.h): per track a "
        "colour cast (per channel gain sd " << Fixed(sim::kCastGainSd, 2) << "·d, offset sd "
     << Fixed(sim::kCastOffsetSd, 2) << "·d: the three tracks are walked at different times), light drifting "
        "along the track (brightness sd " << Fixed(sim::kDriftSd, 2) << "·d), frame noise 0.03·(1 + d), frames "
        "straddling two patches over " << Fixed(sim::kBorderFrames, 0) << "·d frames at each border, and a supervisor "
        "whose labels switch up to " << Fixed(sim::kLabelLagFrames, 0) << "·d frames early or late. d = 0 is the clean "
        "world of the earlier report. In process, " << settings.sweep_seeds << " seeds per cell, accuracy before → "
        "after merging, with the paper's options and with the learner's defaults; the paper's figures in the "
        "header.\n\n| d |";
  for (const auto& o : terrain)
    md << " " << o.name << " (paper " << Fixed(Paper(o.name).first) << " → " << Fixed(Paper(o.name).second)
       << "), paper's options | " << o.name << ", defaults |";
  md << "\n|---|";
  for (size_t i = 0; i < terrain.size(); i++) md << "---|---|";
  md << "\n";
  for (size_t k = 0; k < settings.sweep.size(); k++) {
    md << "| " << Fixed(settings.sweep[k], 2) << (settings.sweep[k] == settings.difficulty ? " (Table I)" : "") << " |";
    for (const auto& o : terrain) {
      if (k >= o.sweep_before.size()) continue;
      md << " " << Fixed(Summarise(o.sweep_before[k]).mean) << " → " << Fixed(Summarise(o.sweep_after[k]).mean) << " | "
         << Fixed(Summarise(o.sweep_defaults_before[k]).mean) << " → " << Fixed(Summarise(o.sweep_defaults_after[k]).mean)
         << " |";
    }
    md << "\n";
  }
  md << "\n" << Calibration(settings, terrain);
  return md.str() + "\n";
}

std::string PerSeed(const Settings& settings, const std::vector<ScenarioOutcome>& terrain) {
  std::ostringstream md;
  md << "### Per seed (DDS, difficulty " << Fixed(settings.difficulty, 2) << ")\n\n| scenario |";
  for (int s = 1; s <= settings.seeds; s++) md << " " << s << " |";
  md << "\n|---|";
  for (int s = 1; s <= settings.seeds; s++) md << "---|";
  md << "\n";
  for (const auto& o : terrain) {
    md << "| " << o.name << " before |";
    for (const auto& r : o.runs) md << " " << Fixed(r.before) << " |";
    md << "\n| " << o.name << " after |";
    for (const auto& r : o.runs) md << " " << Fixed(r.after) << " |";
    md << "\n";
  }
  md << "\n";
  if (settings.dds && !terrain.empty() && !terrain[0].runs.empty()) {
    std::vector<double> latency;
    for (const auto& o : terrain)
      for (const auto& r : o.runs) latency.push_back(r.merge_seconds);
    md << "Time from the source's `train` call to the target's merged version being visible: " << MeanSd(latency)
       << " s. Provenance of the merged model as `show` lists it: `" << terrain[0].runs[0].provenance << "`, version "
       << terrain[0].runs[0].version_before << " → " << terrain[0].runs[0].version_after << ".\n\n";
  }
  return md.str();
}

std::string Extraction(const std::vector<ScenarioOutcome>& terrain) {
  std::ostringstream md;
  md << "What EXTRACT draws from the source model (in process, the paper's options: N = 200 codes per class), "
        "with the learner as built and with the paper's literal generator (`whiten_code: false`), and what the "
        "merge gives with the latter:\n\n| scenario | rows extracted | target's replayed samples deleted in the "
        "merge (ε) | median distance to the nearest source frame of the same label | the same, literal generator "
        "| accuracy after merging, literal generator |\n|---|---|---|---|---|---|\n";
  for (const auto& o : terrain)
    md << "| " << o.name << " | " << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.extracted; }), 0) << " | "
       << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.deleted; }), 0) << " | "
       << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.extract_distance; }), 3) << " | "
       << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.no_whiten_distance; }), 3) << " | "
       << MeanSd(Collect(o.runs, [](const PairResult& r) { return r.no_whiten; })) << " |\n";
  md << "\nDistances are in RGB units.\n\n";
  return md.str();
}

std::string Scenarios(const std::vector<ScenarioOutcome>& terrain) {
  std::ostringstream md;
  md << "### Scenarios (Fig. 1)\n\nThe paper's Fig. 1 is a picture; this is how lib/sim/hexapod.cc lays the "
     << "three tracks out (fabric:label, one patch each, walked in this order):\n\n"
     << "| scenario | tests | tracks |\n|---|---|---|\n";
  for (const auto& o : terrain) md << "| " << o.name << " | " << o.purpose << " | " << o.layout << " |\n";
  md << "\nA target that has seen one class predicts it everywhere, so ADD's accuracy before merging is the share "
        "of that class on the test track (0.50 here at any difficulty); the paper's 0.88 implies a test track "
        "mostly of the target's class, or a target track holding some of the other, which Fig. 1 does not show. "
        "Elsewhere the difficulty moves the figures: a fabric a robot never saw goes to whichever class its "
        "model extrapolates to, and a colour cast between the tracks makes known fabrics look like others.\n\n"
     << "### Fig. 4: RGB features on their two principal axes (seed 1)\n\n"
     << "Left and middle: the supervisor's labels on tracks 1 and 2; right: the merged model's predictions on the "
        "test track (the replica's, byte-identical to the daemon's). Triangles: the fabrics' mean colours. Easy is "
        "blue, hard orange, as in the paper.\n\n";
  for (const auto& o : terrain)
    if (!o.plot.empty()) md << "![" << o.name << "](" << o.plot << ")\n\n";
  return md.str();
}

}  // namespace

std::string TerrainSection(const Settings& settings, const std::vector<ScenarioOutcome>& terrain) {
  if (terrain.empty()) return "";
  return "# The paper's hexapod worlds\n\n" + TableOne(settings, terrain) + Sweep(settings, terrain) +
         PerSeed(settings, terrain) + Extraction(terrain) + Scenarios(terrain);
}

}  // namespace rmx::repro
