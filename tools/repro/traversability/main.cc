// repro-traversability: traversability cost transfer by certainty (κ relation, eq. 1-3, Table 1)
// between two real rmxd processes over DDS. Per seed: a student (tilt cost) walks Chiffon and Hall,
// a teacher (slowdown cost) walks Room and Hall, both observe Hall and publish rmx/Certainty, the
// student agrees κ with the teacher over rmx/Mapping and merges the teacher's model into two learners
// (the paper's selection rule and our stricter one); both are evaluated on held-out Room and Chiffon
// segments against the student's own cost. Writes docs/results/traversability.md and PNG plots.
// Every figure comes from the daemons' eval / predict / negotiate replies.
//
//   build/bin/repro-traversability               # the report: 10 seeds, 300 segments per area
//   build/bin/repro-traversability --quick       # 2 seeds, 120 segments, small nets: a smoke test
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/team.h"
#include "sim/terrain.h"

namespace rmx::repro {
namespace {

using tools::Json;
using sim::CaveArea;
using sim::TerrainSegment;

constexpr uint64_t kStudentObserver = 101, kTeacherObserver = 202;
constexpr double kTrainShare = 0.7;
const char* const kRules[2] = {"paper", "strict"};

struct Settings {
  int domain = 190;
  int seeds = 10;
  int segments = 300;
  bool small = false;  // small nets (the --quick smoke test)
  std::string workdir = "/tmp/rmx-repro-traversability";
  std::string out = "docs/results";
  std::string command_line;
};

struct AreaRun {
  double own_mse = 0;
  double merged_mse[2] = {};
  long teacher[2] = {}, rows = 0;
  long better[2] = {}, worse[2] = {};  // segments where the merged answer is closer / further than the student's
};

struct SeedRun {
  double kappa = 0, spread = 0;
  long samples = 0, offered = 0;
  double negotiate_s = 0;  // from the negotiate call to the agreed mapping
  AreaRun room, chiffon;
};

std::vector<TerrainSegment> Part(const sim::CaveTerrain& t, CaveArea area, bool train) {
  const auto& s = t.Segments(area);
  const auto cut = s.begin() + long(kTrainShare * double(s.size()));
  return train ? std::vector<TerrainSegment>(s.begin(), cut) : std::vector<TerrainSegment>(cut, s.end());
}

std::vector<TerrainSegment> Join(std::vector<TerrainSegment> a, const std::vector<TerrainSegment>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

Json Options(const Settings& s, const std::string& selection) {
  Json o = {{"selection", selection}};
  if (s.small) o.update({{"channels", 4}, {"regressor_epochs", 150}, {"autoencoder_epochs", 100}});
  return o;
}

Json Dims() {
  Json d = Json::array();
  for (const auto& n : sim::ElevationFeatureNames()) d.push_back(n);
  return d;
}

Json StudentConfig(const Settings& s, uint64_t seed) {
  Json learners = Json::array();
  for (const char* rule : kRules)
    learners.push_back({{"name", rule}, {"kind", "traversability"}, {"domain", "elevation"}, {"seed", seed},
                        {"options", Options(s, rule)}, {"merge_from", {"teacher"}}});
  return {{"robot_id", "student"}, {"domains", {{"elevation", Dims()}}}, {"learners", learners},
          {"merge", {{"policy", "auto"}}}, {"train", {{"auto", false}}}};
}

Json TeacherConfig(const Settings& s, uint64_t seed) {
  return {{"robot_id", "teacher"}, {"domains", {{"elevation", Dims()}}},
          {"learners", {{{"name", "cost"}, {"kind", "traversability"}, {"domain", "elevation"}, {"seed", seed + 1000},
                         {"options", Options(s, "paper")}}}},
          {"merge", {{"policy", "off"}}}, {"train", {{"auto", false}}}};
}

Json Rows(const core::Dataset& d, const std::string& learner) {
  Json a = tools::DatasetArgs(d);
  a["learner"] = learner;
  return a;
}

Result<SeedRun> RunSeed(const Settings& s, uint64_t seed) {
  sim::CaveOptions co;
  co.segments_per_area = s.segments;
  RMX_ASSIGN_OR_RETURN(sim::CaveTerrain t, sim::CaveTerrain::Make(seed, co));
  const std::string dir = s.workdir + "/seed-" + std::to_string(seed);
  std::filesystem::remove_all(dir);
  RMX_ASSIGN_OR_RETURN(std::unique_ptr<tools::Team> team, tools::Team::Create(s.domain, dir));
  RMX_RETURN_IF_ERROR(team->Start(StudentConfig(s, seed)));
  RMX_RETURN_IF_ERROR(team->Start(TeacherConfig(s, seed)));
  RMX_RETURN_IF_ERROR(team->WaitUntil([&] {
    auto p = team->Call("student", "peers");
    return p.ok() && (*p)["peers"].size() == 1 && (*p)["peers"][0]["alive"] == true;
  }, std::chrono::seconds(20), "the student to see the teacher"));

  const core::Dataset student_train =
      t.Labelled(Join(Part(t, CaveArea::kChiffon, true), Part(t, CaveArea::kHall, true)), sim::CostPolicy::kTilt, kStudentObserver);
  const core::Dataset teacher_train =
      t.Labelled(Join(Part(t, CaveArea::kRoom, true), Part(t, CaveArea::kHall, true)), sim::CostPolicy::kSlowdown, kTeacherObserver);
  for (const char* rule : kRules) RMX_RETURN_IF_ERROR(team->Ingest("student", rule, student_train).status());
  RMX_RETURN_IF_ERROR(team->Ingest("teacher", "cost", teacher_train).status());
  RMX_RETURN_IF_ERROR(team->Call("student", "train", Json::object(), std::chrono::minutes(20)).status());
  RMX_RETURN_IF_ERROR(team->Call("teacher", "train", Json::object(), std::chrono::minutes(20)).status());

  // Shared context: every Hall segment, each robot sensing it with its own noise.
  const auto& hall = t.Segments(CaveArea::kHall);
  RMX_RETURN_IF_ERROR(team->Call("student", "observe", tools::DatasetArgs(t.Labelled(hall, sim::CostPolicy::kTilt, kStudentObserver))).status());
  RMX_RETURN_IF_ERROR(team->Call("teacher", "observe", tools::DatasetArgs(t.Labelled(hall, sim::CostPolicy::kSlowdown, kTeacherObserver))).status());
  RMX_RETURN_IF_ERROR(team->WaitUntil([&] {
    auto m = team->Call("student", "mappings");
    return m.ok() && !(*m)["peer_observations"].empty() &&
           (*m)["peer_observations"][0]["certainties"].get<long>() >= long(hall.size());
  }, std::chrono::seconds(30), "the teacher's certainty scores"));

  SeedRun run;
  const auto t0 = std::chrono::steady_clock::now();
  RMX_ASSIGN_OR_RETURN(Json n, team->Call("student", "negotiate", {{"peer", "teacher"}, {"kind", "traversability"}}));
  run.negotiate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.kappa = n["mapping"]["scalars"]["kappa"];
  run.spread = n["mapping"]["scalars"]["kappa_spread"];
  run.samples = n["mapping"]["samples"];
  run.offered = long(hall.size());
  RMX_RETURN_IF_ERROR(team->WaitUntil([&] {
    auto st = team->Call("student", "stats");
    if (!st.ok()) return false;
    int merged = 0;
    for (const auto& l : (*st)["learners"]) merged += l["figures"].value("merged", 0.0) == 1.0;
    return merged == 2;
  }, std::chrono::seconds(60), "both student learners to merge the teacher"));

  for (CaveArea area : {CaveArea::kRoom, CaveArea::kChiffon}) {
    AreaRun& a = area == CaveArea::kRoom ? run.room : run.chiffon;
    const auto test = Part(t, area, false);
    const core::Dataset rows = t.Labelled(test, sim::CostPolicy::kTilt, kStudentObserver);
    for (int r = 0; r < 2; r++) {
      RMX_ASSIGN_OR_RETURN(Json e, team->Eval("student", kRules[r], rows));
      a.merged_mse[r] = e["mse"];
      a.teacher[r] = e["answered_by"]["teacher"];
      a.rows = e["evaluated"];
      RMX_ASSIGN_OR_RETURN(Json p, team->Call("student", "predict", Rows(rows, kRules[r])));
      double own_se = 0;
      for (size_t i = 0; i < test.size(); i++) {
        const Json& row = p["predictions"][i];
        const double truth = test[i].tilt_cost, own = row["scores"]["own_cost"], merged = row["value"];
        own_se += (own - truth) * (own - truth);
        if (std::abs(merged - truth) < std::abs(own - truth) - 1e-12) a.better[r]++;
        if (std::abs(merged - truth) > std::abs(own - truth) + 1e-12) a.worse[r]++;
      }
      a.own_mse = own_se / double(test.size());  // the student's own model, the same under both rules
    }
  }
  (void)team->Stop("student");
  (void)team->Stop("teacher");
  return run;
}

struct Stat {
  double mean = 0, sd = 0;
};
Stat Of(const std::vector<double>& v) {
  Stat s;
  for (double x : v) s.mean += x / double(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean) / std::max<double>(1, double(v.size()) - 1);
  s.sd = std::sqrt(s.sd);
  return s;
}

std::string F(double v, int d = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

Status Write(const Settings& s, const std::vector<SeedRun>& runs, double seconds) {
  std::filesystem::create_directories(s.out);
  std::ostringstream md;
  md << "# Traversability cost transfer by certainty (κ relation) — reproduction over DDS\n\n"
     << "Generated by `" << s.command_line << "` in " << F(seconds / 60, 1) << " min on this machine: "
     << runs.size() << " seeds, " << s.segments << " segments per area (70 % walked, 30 % held out), "
     << (s.small ? "small nets (--quick: a smoke test, not the report's figures)" : "the learner's default nets")
     << ". Each seed starts two rmxd processes (student, teacher) on DDS domain " << s.domain
     << "; every figure below is read from their replies (eval, predict, negotiate).\n\n"
     << "Set-up as the paper's §4 on a simulated cave (lib/sim/terrain.h): the student's cost is its tilt "
        "(pitch/roll, degrees), the teacher's its slowdown (eq. 4, ×10); the student walked Chiffon + Hall, the "
        "teacher Room + Hall. Both observe every Hall segment and publish (cost, u = −log e) on rmx/Certainty; "
        "the student proposes κ (eq. 1–2, θ = 3) over rmx/Mapping, the teacher re-estimates it from its side and "
        "accepts; the student's two learners then merge the teacher's model: `paper` (eq. 3: the more certain "
        "model answers) and `strict` (ours: the teacher answers only where the student is not certain by eq. 1 "
        "and the teacher is more certain). Ground truth is the student's own cost on held-out segments.\n\n";
  std::vector<double> kappa, samples;
  for (const auto& r : runs) kappa.push_back(r.kappa), samples.push_back(double(r.samples));
  md << "κ = " << F(Of(kappa).mean, 3) << " ± " << F(Of(kappa).sd, 3) << " (mean ± sd over seeds), from "
     << F(Of(samples).mean, 1) << " of " << runs[0].offered << " Hall segments certain on both sides.\n\n";
  md << "## Table 1 (MSE against the student's cost, mean over seeds)\n\n"
     << "| | Room (rmx) | Room (paper) | Chiffon (rmx) | Chiffon (paper) |\n|---|---|---|---|---|\n";
  std::vector<double> own[2], merged[2][2], teacher[2][2], better[2][2], worse[2][2];
  long rows[2] = {};
  for (const auto& r : runs)
    for (int a = 0; a < 2; a++) {
      const AreaRun& x = a == 0 ? r.room : r.chiffon;
      own[a].push_back(x.own_mse);
      rows[a] += x.rows;
      for (int k = 0; k < 2; k++) {
        merged[a][k].push_back(x.merged_mse[k]);
        teacher[a][k].push_back(double(x.teacher[k]));
        better[a][k].push_back(double(x.better[k]));
        worse[a][k].push_back(double(x.worse[k]));
      }
    }
  auto pct = [](double before, double after) { return 100 * (before - after) / before; };
  md << "| Default (student alone) | " << F(Of(own[0]).mean) << " ± " << F(Of(own[0]).sd) << " | 6.19 | "
     << F(Of(own[1]).mean) << " ± " << F(Of(own[1]).sd) << " | 2.70 |\n";
  md << "| Transfer, eq. 3 | " << F(Of(merged[0][0]).mean) << " ± " << F(Of(merged[0][0]).sd) << " | 4.10 | "
     << F(Of(merged[1][0]).mean) << " ± " << F(Of(merged[1][0]).sd) << " | 2.98 |\n";
  md << "| Percentage improvement, eq. 3 | " << F(pct(Of(own[0]).mean, Of(merged[0][0]).mean), 1) << " % | 33.76 % | "
     << F(pct(Of(own[1]).mean, Of(merged[1][0]).mean), 1) << " % | −10.00 % |\n";
  md << "| Transfer, strict rule (ours) | " << F(Of(merged[0][1]).mean) << " ± " << F(Of(merged[0][1]).sd) << " | — | "
     << F(Of(merged[1][1]).mean) << " ± " << F(Of(merged[1][1]).sd) << " | — |\n";
  md << "| Percentage improvement, strict | " << F(pct(Of(own[0]).mean, Of(merged[0][1]).mean), 1) << " % | — | "
     << F(pct(Of(own[1]).mean, Of(merged[1][1]).mean), 1) << " % | — |\n\n";
  md << "MSE in deg² (the simulated tilt cost); the paper's are in its own cost units, so compare the "
        "improvements, not the magnitudes.\n\n";
  md << "## Fig. 4 (usage and per-segment improvement, summed over seeds)\n\n"
     << "| area | rule | segments | teacher answered | merged closer than student | merged further |\n|---|---|---|---|---|---|\n";
  for (int a = 0; a < 2; a++)
    for (int k = 0; k < 2; k++) {
      double t = 0, b = 0, w = 0;
      for (size_t i = 0; i < runs.size(); i++) t += teacher[a][k][i], b += better[a][k][i], w += worse[a][k][i];
      md << "| " << (a == 0 ? "Room" : "Chiffon") << " | " << kRules[k] << " | " << rows[a] << " | " << long(t) << " | "
         << long(b) << " | " << long(w) << " |\n";
    }
  md << "\n![usage](traversability-usage.png)\n\n![MSE per seed](traversability-mse.png)\n\n";
  md << "## Per seed\n\n| seed | κ | certain pairs | negotiation (s) | Room own | Room eq. 3 | Room strict | Chiffon own | Chiffon eq. 3 | Chiffon strict |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < runs.size(); i++) {
    const auto& r = runs[i];
    md << "| " << i + 1 << " | " << F(r.kappa, 3) << " | " << r.samples << " | " << F(r.negotiate_s, 3) << " | "
       << F(r.room.own_mse) << " | " << F(r.room.merged_mse[0]) << " | " << F(r.room.merged_mse[1]) << " | "
       << F(r.chiffon.own_mse) << " | " << F(r.chiffon.merged_mse[0]) << " | " << F(r.chiffon.merged_mse[1]) << " |\n";
  }
  md << "\n## Reading\n\nOn Room, which only the teacher walked, the merged predictor "
     << (Of(merged[0][0]).mean < Of(own[0]).mean ? "improves" : "does not improve") << " on the student alone ("
     << F(pct(Of(own[0]).mean, Of(merged[0][0]).mean), 1) << " %, paper +33.8 %). On Chiffon, which only the student "
        "walked, the paper's rule "
     << (Of(merged[1][0]).mean > Of(own[1]).mean ? "transfers negatively" : "does not transfer negatively") << " ("
     << F(pct(Of(own[1]).mean, Of(merged[1][0]).mean), 1) << " %, paper −10 %); the strict rule gives "
     << F(pct(Of(own[1]).mean, Of(merged[1][1]).mean), 1) << " % there and "
     << F(pct(Of(own[0]).mean, Of(merged[0][1]).mean), 1) << " % on Room.\n";
  std::ofstream(s.out + "/traversability.md") << md.str();

  // Plots.
  const std::string dat = s.workdir + "/traversability.dat";
  {
    std::ofstream d(dat);
    for (size_t i = 0; i < runs.size(); i++)
      d << i + 1 << " " << runs[i].room.own_mse << " " << runs[i].room.merged_mse[0] << " " << runs[i].room.merged_mse[1]
        << " " << runs[i].chiffon.own_mse << " " << runs[i].chiffon.merged_mse[0] << " " << runs[i].chiffon.merged_mse[1] << "\n";
  }
  const std::string usage = s.workdir + "/usage.dat";
  {
    std::ofstream d(usage);
    for (int a = 0; a < 2; a++)
      for (int k = 0; k < 2; k++) {
        double t = 0, b = 0, w = 0;
        for (size_t i = 0; i < runs.size(); i++) t += teacher[a][k][i], b += better[a][k][i], w += worse[a][k][i];
        d << '"' << (a == 0 ? "Room" : "Chiffon") << " " << kRules[k] << "\" " << rows[a] - long(t) << " " << long(t) << " "
          << long(b) << " " << long(w) << "\n";
      }
  }
  const std::string gp = s.workdir + "/traversability.gp";
  std::ofstream(gp) << "set terminal png size 900,420\n"
                    << "set output '" << s.out << "/traversability-mse.png'\n"
                    << "set multiplot layout 1,2\nset xlabel 'seed'\nset ylabel 'MSE (deg^2)'\nset key top left\n"
                    << "set title 'Room (teacher-only terrain)'\n"
                    << "plot '" << dat << "' u 1:2 w lp t 'student alone', '' u 1:3 w lp t 'transfer eq. 3', '' u 1:4 w lp t 'transfer strict'\n"
                    << "set title 'Chiffon (student-only terrain)'\n"
                    << "plot '" << dat << "' u 1:5 w lp t 'student alone', '' u 1:6 w lp t 'transfer eq. 3', '' u 1:7 w lp t 'transfer strict'\n"
                    << "unset multiplot\n"
                    << "set output '" << s.out << "/traversability-usage.png'\n"
                    << "set style data histograms\nset style histogram clustered\nset style fill solid 0.8 border -1\n"
                    << "set xlabel ''\nset ylabel 'segments (all seeds)'\nset key below\nset xtics rotate by -20\n"
                    << "set multiplot layout 1,2\nset title 'Which model answered'\n"
                    << "plot '" << usage << "' u 2:xtic(1) t 'student', '' u 3 t 'teacher'\n"
                    << "set title 'Transfer vs student alone, per segment'\n"
                    << "plot '" << usage << "' u 4:xtic(1) t 'closer (positive)', '' u 5 t 'further (negative)'\n"
                    << "unset multiplot\n";
  const int rc = std::system(("gnuplot '" + gp + "'").c_str());
  if (rc != 0) return Status::Io("gnuplot failed on " + gp);
  return Status::Ok();
}

}  // namespace
}  // namespace rmx::repro

int main(int argc, char** argv) {
  using namespace rmx;
  repro::Settings s;
  bool quick = false;
  CLI::App app{"Traversability cost transfer (κ relation) over DDS: Table 1 and Fig. 4"};
  app.add_option("--domain", s.domain, "DDS domain id for the daemons (must be unused on this host)")->capture_default_str();
  app.add_option("--seeds", s.seeds, "seeds")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--segments", s.segments, "segments per cave area")->capture_default_str()->check(CLI::Range(20, 100000));
  app.add_option("--workdir", s.workdir, "configs, stores, logs, plot data")->capture_default_str();
  app.add_option("--out", s.out, "where traversability.md and the PNGs go")->capture_default_str();
  app.add_flag("--quick", quick, "2 seeds, 120 segments, small nets (a smoke test, not the report)");
  CLI11_PARSE(app, argc, argv);
  if (quick) s.seeds = 2, s.segments = 120, s.small = true;
  s.command_line = "build/bin/repro-traversability";
  for (int i = 1; i < argc; i++) s.command_line += std::string(" ") + argv[i];
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<repro::SeedRun> runs;
  for (int seed = 1; seed <= s.seeds; seed++) {
    const auto ts = std::chrono::steady_clock::now();
    auto r = repro::RunSeed(s, uint64_t(seed));
    if (!r.ok()) {
      std::fprintf(stderr, "repro-traversability: seed %d: %s\n", seed, r.status().ToString().c_str());
      return 1;
    }
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("seed %d of %d (%.0f s, ~%.0f s left): kappa %.3f (%ld certain); Room own %.2f eq3 %.2f strict %.2f; "
                "Chiffon own %.2f eq3 %.2f strict %.2f\n",
                seed, s.seeds, std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count(),
                el / seed * (s.seeds - seed), r->kappa, r->samples, r->room.own_mse, r->room.merged_mse[0],
                r->room.merged_mse[1], r->chiffon.own_mse, r->chiffon.merged_mse[0], r->chiffon.merged_mse[1]);
    std::fflush(stdout);
    runs.push_back(*r);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Status w = repro::Write(s, runs, seconds);
  if (!w.ok()) {
    std::fprintf(stderr, "repro-traversability: %s\n", w.ToString().c_str());
    return 1;
  }
  std::printf("wrote %s/traversability.md\n", s.out.c_str());
  return 0;
}
