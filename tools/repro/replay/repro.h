// repro-replay: Szadkowski et al. 2020 (ENSGENDEL, inductive transfer between homogeneous robots)
// reproduced between two real rmxd processes over DDS. Shared types of the tool's files:
//   pair_run.cc   one target/source pair over DDS, and its in-process replica and baselines
//   terrain.cc    the four hexapod scenarios (Table I), PCA scatter plots (Fig. 4)
//   digits.cc     the digits of opencv-doc's digits.png split between two robots by class
//   report.cc     docs/results/replay.md
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/progress.h"
#include "common/team.h"
#include "core/dataset.h"
#include "core/status.h"

namespace rmx::repro {

using tools::Json;

struct Settings {
  int domain = 150;
  int seeds = 10;                        // per scenario
  int digit_seeds = 10;
  std::vector<std::string> scenarios;    // of sim::ScenarioNames()
  std::string workdir = "out/repro-replay";
  std::string out = "docs/results";      // replay.md and replay-*.png
  std::string digits_png = "/usr/share/doc/opencv-doc/examples/data/digits.png";
  bool digits = true;
  bool dds = true;                       // false: in-process only (a quick look; not for the report)
  int steps_per_patch = 100;
  int epochs = 10;                       // M
  std::string command_line;              // for the report
  tools::Progress* progress = nullptr;   // pair runs done of all; null = no progress display
};

// One target/source pair: each robot's own data, the test set, the learner's replay options.
struct PairSpec {
  std::string label;                     // e.g. "ADD seed 3", for logs
  std::string learner = "terrain";
  std::string domain = "color.rgb";
  std::vector<std::string> dims = {"r", "g", "b"};
  Json options = Json::object();         // replay learner options
  uint64_t target_seed = 1, source_seed = 2;
  core::Dataset target_data, source_data, test;
};

// What the target's daemon reported, and what the in-process runs computed.
struct PairResult {
  // Over DDS (from the target daemon's eval replies); NaN when the DDS run was skipped.
  double before = 0, after = 0;
  uint64_t version_before = 0, version_after = 0;
  std::string provenance;                // "owner/learner@version (mapping)", from `show`
  std::string checksum;                  // of the target's merged model, from `models`
  double merge_seconds = 0;              // from the source's train reply to the target's new version
  // In process, with the same seeds and data: the replica of the DDS run (its merged model sealed
  // as the daemon seals it must have the same checksum), the naive baseline and an ablation.
  double replica_before = 0, replica_after = 0;
  std::string replica_checksum;
  double naive = 0;                      // retrain from scratch on own data + EXTRACT(source)
  double no_delete = 0;                  // UPDATE(EXTRACT(source), target) with epsilon = 0
  double source_only = 0;                // the source's own model on the test set
  std::vector<std::string> merged_predictions;  // replica's merged model, per test row
  double extracted = 0;                  // rows EXTRACT(source) gave
  double deleted = 0;                    // replayed samples the replica's merge deleted within epsilon
  double extract_distance = 0;           // their median distance to the nearest source frame of their label
  // The paper's literal generator (whiten_code off) on both robots: merged accuracy, and the median
  // distance of what EXTRACT then draws.
  double no_whiten = 0, no_whiten_distance = 0;
};

// Runs one pair over DDS (when settings.dds) and in process. kTimeout / kFailedPrecondition with
// the daemon's log tail when a daemon does not start, refuses a call, or the merge does not arrive.
Result<PairResult> RunPair(const Settings& settings, const PairSpec& spec, const std::string& workdir);

// One learner trained on both robots' data at once (the target's seed): its test accuracy, an upper
// reference for what merging can recover.
Result<double> JointAccuracy(const PairSpec& spec);

struct Summary {
  double mean = 0, sd = 0;  // sd over seeds (n-1 denominator; 0 for one seed)
  int n = 0;
};
Summary Summarise(const std::vector<double>& values);

struct ScenarioOutcome {
  std::string name, purpose;
  std::vector<PairResult> runs;  // one per seed
  std::string plot;              // PNG file name in settings.out, "" if none
  std::string layout;            // the tracks, for the report
};

struct DigitsOutcome {
  std::string features;          // how the feature vectors were made
  std::vector<std::string> target_classes, source_classes;
  long train_per_robot = 0, test_rows = 0;
  std::vector<PairResult> runs;
  std::vector<double> joint;     // one learner on both robots' data, per seed (in process)
  std::vector<std::vector<double>> per_class_after;  // recall per class 0..9 after merging (replica)
  std::string options;
  Status status;                 // not ok: digits skipped, with the reason
};

Result<std::vector<ScenarioOutcome>> RunTerrain(const Settings& settings);
DigitsOutcome RunDigits(const Settings& settings);
Status WriteReport(const Settings& settings, const std::vector<ScenarioOutcome>& terrain, const DigitsOutcome& digits,
                   double seconds);

// Helpers shared by the files.
double Accuracy(const std::vector<std::string>& truth, const std::vector<std::string>& predicted);
std::string Fixed(double v, int digits = 2);
// Runs a shell command; kIo with its exit status when it fails.
Status Shell(const std::string& command);

}  // namespace rmx::repro
