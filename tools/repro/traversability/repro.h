// repro-traversability: traversability cost transfer by certainty (κ relation, eq. 1-3, Table 1)
// between two real rmxd processes over DDS. Per seed: a student (tilt cost) walks Chiffon and Hall,
// a teacher (slowdown cost) walks Room and Hall, both observe Hall and publish rmx/Certainty, the
// student agrees κ with the teacher over rmx/Mapping and merges the teacher's model into two learners
// (the paper's selection rule and our stricter one); both are evaluated on held-out Room and Chiffon
// segments against the student's own cost. The world's difficulty is how differently the teacher's
// cost is made from the student's (sim::CaveOptions::policy_divergence), swept in the report.
//   run.cc     one seed over DDS
//   report.cc  docs/results/traversability.md; results.cc traversability.json and the plots
#pragma once

#include <string>
#include <vector>

#include "common/results.h"
#include "common/team.h"
#include "core/status.h"

namespace rmx::repro {

using tools::Json;

inline const char* const kRules[2] = {"paper", "strict"};

struct Settings {
  int domain = 190;
  int seeds = 10;                  // at the default divergence
  double divergence = 1.0;         // the teacher's cost policy (sim::CaveOptions::policy_divergence)
  std::vector<double> sweep = {0, 0.25, 0.5, 0.75};  // further divergences, sweep_seeds each
  int sweep_seeds = 5;
  int segments = 300;
  bool small = false;  // small nets (the --quick smoke test)
  std::string workdir = "out/repro-traversability";
  std::string out = "docs/results";
  std::string command_line;
};

struct AreaRun {
  double own_mse = 0;
  double merged_mse[2] = {};
  long teacher[2] = {}, rows = 0;
  long better[2] = {}, worse[2] = {};  // segments where the merged answer is closer / further than the student's
  double true_offset = 0;  // mean of (student's cost - teacher's cost) over the area's test segments (the sim's truth)
};

struct SeedRun {
  double divergence = 0;
  double kappa = 0, spread = 0;
  long samples = 0, offered = 0;
  double negotiate_s = 0;  // from the negotiate call to the agreed mapping
  AreaRun room, chiffon;
};

// One seed over DDS: kFailedPrecondition / kTimeout with the reason when a daemon refuses or is late.
Result<SeedRun> RunSeed(const Settings& s, uint64_t seed, double divergence);

// All the seeds at one divergence.
struct Condition {
  double divergence = 0;
  std::vector<SeedRun> runs;
};

// Fig. 4's counts of an area (0 Room, 1 Chiffon) and rule, summed over a condition's seeds.
struct UsageCount {
  long rows = 0, teacher = 0, better = 0, worse = 0;
};
UsageCount Sum(const Condition& c, int area, int rule);

Status WriteReport(const Settings& s, const std::vector<Condition>& conditions, double seconds);
tools::ResultsJson ResultsOf(const Settings& s, const std::vector<Condition>& conditions, double seconds);
Status Plot(const Settings& s, const Condition& headline);

// Table 1 of the paper: MSE Room 6.19 -> 4.10 (+33.76 %), Chiffon 2.70 -> 2.98 (-10 %).
inline constexpr double kPaperRoomOwn = 6.19, kPaperRoomTransfer = 4.10, kPaperRoomGain = 33.76;
inline constexpr double kPaperChiffonOwn = 2.70, kPaperChiffonTransfer = 2.98, kPaperChiffonGain = -10.0;
inline constexpr double kPaperKappa = -0.52;

}  // namespace rmx::repro
