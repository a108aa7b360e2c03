// repro-qreuse: Q-value reuse (Barrett, Taylor & Stone 2010) between real rmxd processes over DDS.
// Source robots learn the 2-joint (SOURCE) or 4-joint (TARGET) arm task in simulation ("-sim") or on
// the "robot" ("-robot", a differently tuned copy); each target robot agrees χX/χA with its source
// over rmx/Mapping, merges the source's published Q-function and learns TARGET_ROB on top. Every
// daemon hosts one learner per seed, so that all seeds of a condition run in one process and a seed's
// target is paired with the same seed learning from scratch. Curves are the learners' running reward
// (25-episode window) read from `stats` after every --step episodes.
//
// Conditions (paper §4-5, Fig. 5-10): scratch; 1 SOURCE_ROB; 2 SOURCE_SIM; 3 TARGET_SIM;
// 4 SOURCE_SIM -> SOURCE_ROB; 5 SOURCE_SIM -> TARGET_SIM; strong transfer = condition 1 shifted by
// the source's episodes; and the simulator-only pair TARGET_SIM from scratch vs from SOURCE_SIM.
//
//   build/bin/repro-qreuse              # the report: 30 seeds
//   build/bin/repro-qreuse --quick      # 3 seeds, short runs: a smoke test
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "common/team.h"

namespace rmx::repro {
namespace {

using tools::Json;

struct Settings {
  int domain = 195;
  int seeds = 30;
  int target_episodes = 200;       // TARGET_ROB (the paper: 50 on the robot)
  int sim_target_episodes = 1000;  // the simulator-only pair (the paper: 1000)
  int step = 5;                    // episodes between readings of the running reward (TARGET_ROB)
  int sim_step = 25;               // the same in the simulator-only pair
  int source_sim_episodes = 1000;  // SOURCE_SIM and TARGET_SIM as sources (the paper: 1000 in simulation)
  int source_robot_episodes = 50;  // SOURCE_ROB as a source (the paper: 50)
  std::string workdir = "/tmp/rmx-repro-qreuse";
  std::string out = "docs/results";
  std::string command_line;
};

const Json kArm2 = {"shoulder_pitch", "shoulder_pitch_vel", "shoulder_roll", "shoulder_roll_vel"};
const Json kArm4 = {"shoulder_pitch", "shoulder_pitch_vel", "shoulder_roll", "shoulder_roll_vel",
                    "elbow_roll",     "elbow_roll_vel",     "elbow_yaw",     "elbow_yaw_vel"};

// A robot: one learner per seed ("s1".."sN") of `task`, each merging `source`'s learner of the same
// seed (if any).
struct RobotSpec {
  std::string id, task, source;  // source: "" for none
  int episodes = 0;              // learned before being used as a source / the curve's length
  bool is_source = false;        // trained once, published
  int step = 0;                  // episodes per train call of a target (0: Settings::step)
};

int Step(const Settings& s, const RobotSpec& r) { return r.step > 0 ? r.step : s.step; }

Json Config(const Settings& s, const RobotSpec& r) {
  const bool arm2 = r.task.rfind("arm2", 0) == 0;
  Json learners = Json::array();
  for (int k = 1; k <= s.seeds; k++) {
    // Seeds: targets k (paired with scratch), sources 1000·(role) + k, so no two roles share exploration.
    const int seed = r.is_source ? int(std::hash<std::string>{}(r.id) % 1000) * 1000 + k : k;
    Json l = {{"name", "s" + std::to_string(k)}, {"kind", "q-reuse"}, {"domain", "arm"}, {"seed", seed},
              {"options", {{"task", r.task}, {"episodes_per_train", r.is_source ? r.episodes : Step(s, r)}}}};
    if (!r.source.empty()) l["merge_from"] = {r.source + "/s" + std::to_string(k)};
    learners.push_back(l);
  }
  return {{"robot_id", r.id}, {"domains", {{"arm", arm2 ? kArm2 : kArm4}}}, {"learners", learners},
          {"merge", {{"policy", r.source.empty() ? "off" : "auto"}}}, {"train", {{"auto", false}}},
          {"publish", {{"on_train", r.is_source}}},
          // A target stores a version per reading: keep the store small.
          {"history", {{"keep_versions", r.is_source ? 0 : 2}}}};
}

struct Curve {
  std::vector<int> episodes;
  std::vector<std::vector<double>> reward;  // [reading][seed]
};

Result<std::map<std::string, double>> Figures(tools::Team& team, const std::string& robot, const std::string& figure) {
  RMX_ASSIGN_OR_RETURN(Json st, team.Call(robot, "stats"));
  std::map<std::string, double> out;
  for (const auto& l : st["learners"]) out[l["name"]] = l["figures"][figure].get<double>();
  return out;
}

Status WaitAlive(tools::Team& team, const std::string& robot, const std::string& peer) {
  return team.WaitUntil([&] {
    auto p = team.Call(robot, "peers");
    if (!p.ok()) return false;
    for (const auto& x : (*p)["peers"])
      if (x["robot_id"] == peer && x["alive"] == true) return true;
    return false;
  }, std::chrono::seconds(30), robot + " to see " + peer);
}

Status WaitMerged(tools::Team& team, const Settings& s, const std::string& robot, int sources) {
  return team.WaitUntil([&] {
    auto f = Figures(team, robot, "source_depth");
    if (!f.ok()) return false;
    for (int k = 1; k <= s.seeds; k++)
      if ((*f)["s" + std::to_string(k)] < sources) return false;
    return true;
  }, std::chrono::seconds(120), robot + " to merge its sources");
}

// Makes `r` a source (or a chained source): negotiates with its own source, waits for the merge,
// trains once (all of its episodes) and so publishes.
Status PrepareSource(tools::Team& team, const Settings& s, const RobotSpec& r, int depth) {
  RMX_RETURN_IF_ERROR(team.Start(Config(s, r)));
  if (!r.source.empty()) {
    RMX_RETURN_IF_ERROR(WaitAlive(team, r.id, r.source));
    RMX_RETURN_IF_ERROR(team.Call(r.id, "negotiate", {{"peer", r.source}, {"kind", "q-reuse"}}).status());
    RMX_RETURN_IF_ERROR(WaitMerged(team, s, r.id, depth));
  }
  return team.Call(r.id, "train", Json::object(), std::chrono::minutes(60)).status();
}

Result<Curve> RunTarget(tools::Team& team, const Settings& s, const RobotSpec& r, int depth, double* negotiate_s) {
  RMX_RETURN_IF_ERROR(team.Start(Config(s, r)));
  if (!r.source.empty()) {
    RMX_RETURN_IF_ERROR(team.WaitUntil([&] {
      auto m = team.Call(r.id, "models", {{"peer", r.source}});
      return m.ok() && long((*m)["models"].size()) >= s.seeds;
    }, std::chrono::seconds(120), r.id + " to receive " + r.source + "'s models"));
    RMX_RETURN_IF_ERROR(WaitAlive(team, r.id, r.source));
    const auto t0 = std::chrono::steady_clock::now();
    RMX_RETURN_IF_ERROR(team.Call(r.id, "negotiate", {{"peer", r.source}, {"kind", "q-reuse"}}).status());
    if (negotiate_s) *negotiate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    RMX_RETURN_IF_ERROR(WaitMerged(team, s, r.id, depth));
  }
  Curve c;
  for (int done = Step(s, r); done <= r.episodes; done += Step(s, r)) {
    RMX_RETURN_IF_ERROR(team.Call(r.id, "train", Json::object(), std::chrono::minutes(60)).status());
    RMX_ASSIGN_OR_RETURN(auto f, Figures(team, r.id, "running_reward"));
    std::vector<double> row;
    for (int k = 1; k <= s.seeds; k++) row.push_back(f["s" + std::to_string(k)]);
    c.episodes.push_back(done);
    c.reward.push_back(row);
  }
  (void)team.Stop(r.id);
  return c;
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
// Paired t statistic of a - b.
double PairedT(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (size_t i = 0; i < a.size(); i++) d.push_back(a[i] - b[i]);
  const Stat st = Of(d);
  return st.sd > 0 ? st.mean / (st.sd / std::sqrt(double(d.size()))) : 0;
}
std::string F(double v, int d = 1) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

struct Condition {
  std::string key, label;
  RobotSpec target;
  int depth = 0;
  Curve curve;
  double negotiate_s = 0;
};

// What the measurements say about each of the paper's findings (computed, not written by hand).
std::string Reading(const Settings& s, const std::vector<Condition>& conds) {
  std::map<std::string, const Condition*> by;
  for (const auto& c : conds) by[c.key] = &c;
  auto at = [&](const std::string& key, int e) -> std::vector<double> {
    const Curve& c = by.at(key)->curve;
    for (size_t i = 0; i < c.episodes.size(); i++)
      if (c.episodes[i] == e) return c.reward[i];
    return c.reward.back();
  };
  const int last = s.target_episodes, sim_last = s.sim_target_episodes;
  // Two-sided 5 % critical value of Student's t for df = seeds - 1 (tabled to 30, then 1.96 + 2.4/df,
  // within 0.002 of the exact value).
  static const double kT975[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  const int df = s.seeds - 1;
  const double tcrit = df <= 30 ? kT975[df - 1] : 1.96 + 2.4 / df;
  std::ostringstream o;
  int early = 0;
  for (const char* k : {"t1", "t2", "t3", "t4", "t5"}) early += PairedT(at(k, 25), at("scratch", 25)) > tcrit;
  o << "- Ours, early: " << early << " of the 5 transfers to TARGET_ROB are significantly above no transfer at "
       "episode 25 (paired t > " << F(tcrit, 2) << ").\n";
  int late = 0;
  for (const char* k : {"t1", "t2", "t3", "t4", "t5"}) late += PairedT(at(k, last), at("scratch", last)) > tcrit;
  o << "- Ours, at episode " << last << ": " << late << " of the 5 are still significantly above no transfer (no "
       "transfer " << F(Of(at("scratch", last)).mean) << ", transfers " ;
  double lo = 1e9, hi = -1e9;
  for (const char* k : {"t1", "t2", "t3", "t4", "t5"}) lo = std::min(lo, Of(at(k, last)).mean), hi = std::max(hi, Of(at(k, last)).mean);
  o << F(lo) << " to " << F(hi) << ").\n";
  const double m1 = Of(at("t1", 25)).mean, m2 = Of(at("t2", 25)).mean, m3 = Of(at("t3", 25)).mean;
  o << "- Ours, one-step at episode 25: TARGET_SIM " << F(m3) << ", SOURCE_SIM " << F(m2) << ", SOURCE_ROB " << F(m1)
    << " — TARGET_SIM " << (m3 > std::max(m1, m2) ? "gives" : "does not give") << " the biggest early improvement, "
    << "SOURCE_SIM " << (m2 > m1 ? "beats" : "does not beat") << " SOURCE_ROB.\n";
  const double m4 = Of(at("t4", 25)).mean, m5 = Of(at("t5", 25)).mean;
  o << "- Ours, two-step at episode 25: SOURCE_SIM → SOURCE_ROB " << F(m4) << " (one step from SOURCE_ROB " << F(m1)
    << "), SOURCE_SIM → TARGET_SIM " << F(m5) << " (one step from TARGET_SIM " << F(m3) << ").\n";
  const double ts = PairedT(at("sim-transfer", sim_last), at("sim-scratch", sim_last));
  o << "- Ours, simulator at episode " << sim_last << ": transfer " << F(Of(at("sim-transfer", sim_last)).mean)
    << " vs no transfer " << F(Of(at("sim-scratch", sim_last)).mean) << ", paired t = " << F(ts, 2) << " ("
    << (ts > tcrit ? "significant" : "not significant") << " at 5 %; the paper reports its final difference significant at 99 %).\n";
  return o.str();
}

Status Write(const Settings& s, const std::vector<Condition>& conds, double seconds) {
  std::filesystem::create_directories(s.out);
  const Condition* scratch = nullptr;
  for (const auto& c : conds)
    if (c.key == "scratch") scratch = &c;
  std::ostringstream md;
  md << "# Q-value reuse (Barrett, Taylor & Stone 2010) — reproduction over DDS\n\n"
     << "Generated by `" << s.command_line << "` in " << F(seconds / 60) << " min on this machine: " << s.seeds
     << " seeds per condition. Every condition is one rmxd process hosting one q-reuse learner per seed; its "
        "source is another rmxd process on DDS domain "
     << s.domain << ". A target negotiates χX/χA with its source over rmx/Mapping (equal names of the state "
        "variables and actions both declare: 4 state variables and 5 actions of the 2-joint task map to the "
        "4-joint task's shoulder), merges the source's published model (Q = Q_source(χ(s), χ(a)) + Q_target) and "
        "learns TARGET_ROB ("
     << s.target_episodes << " episodes). Sources learned " << s.source_sim_episodes << " episodes (-sim) or "
     << s.source_robot_episodes << " (-robot). The running reward (25-episode window) is read from the "
        "daemons' `stats` every "
     << s.step << " episodes (" << s.sim_step << " in the simulator-only pair); ± is the standard deviation over seeds; t is the paired t statistic against "
        "learning from scratch with the same seeds (df = "
     << s.seeds - 1 << ").\n\n";
  // Table at fixed episode counts.
  std::vector<int> marks;
  for (int e : {25, 50, 100, 200, 300, 500, 1000})
    if (e <= s.target_episodes) marks.push_back(e);
  md << "## Running reward of TARGET_ROB at fixed episode counts (weak transfer)\n\n| condition |";
  for (int e : marks) md << " ep. " << e << " |";
  md << " t at ep. 25 |\n|---|";
  for (size_t i = 0; i <= marks.size(); i++) md << "---|";
  md << "\n";
  auto at = [&](const Curve& c, int e) -> const std::vector<double>* {
    for (size_t i = 0; i < c.episodes.size(); i++)
      if (c.episodes[i] == e) return &c.reward[i];
    return nullptr;
  };
  for (const auto& c : conds) {
    if (c.target.task != "arm4-robot") continue;
    md << "| " << c.label << " |";
    for (int e : marks) {
      const auto* v = at(c.curve, e);
      md << " " << (v ? F(Of(*v).mean) + " ± " + F(Of(*v).sd) : "—") << " |";
    }
    const auto* v = at(c.curve, 25);
    const auto* b = scratch ? at(scratch->curve, 25) : nullptr;
    md << " " << (v && b && &c != scratch ? F(PairedT(*v, *b), 2) : "—") << " |\n";
  }
  // Strong transfer: condition 1 shifted by the source's episodes.
  md << "\n## Strong transfer (Fig. 5b): SOURCE_ROB's " << s.source_robot_episodes
     << " episodes counted against the target\n\n| total episodes | scratch | SOURCE_ROB → TARGET_ROB |\n|---|---|---|\n";
  for (const auto& c : conds) {
    if (c.key != "t1" || !scratch) continue;
    for (int e : marks) {
      const int shifted = e - s.source_robot_episodes;
      const auto* v = shifted > 0 ? at(c.curve, shifted) : nullptr;
      const auto* b = at(scratch->curve, e);
      md << "| " << e << " | " << (b ? F(Of(*b).mean) : "—") << " | "
         << (v ? F(Of(*v).mean) : std::string("(in the source task)")) << " |\n";
    }
  }
  // Simulator-only pair.
  md << "\n## Simulator (Fig. 6a): TARGET_SIM from scratch vs from SOURCE_SIM\n\n| episodes | scratch | transfer | t |\n|---|---|---|---|\n";
  const Condition *sim_scratch = nullptr, *sim_transfer = nullptr;
  for (const auto& c : conds) {
    if (c.key == "sim-scratch") sim_scratch = &c;
    if (c.key == "sim-transfer") sim_transfer = &c;
  }
  if (sim_scratch && sim_transfer)
    for (int e : {25, 50, 100, 200, 300, 500, 1000}) {
      const auto* a = at(sim_transfer->curve, e);
      const auto* b = at(sim_scratch->curve, e);
      if (!a || !b) continue;
      md << "| " << e << " | " << F(Of(*b).mean) << " ± " << F(Of(*b).sd) << " | " << F(Of(*a).mean) << " ± "
         << F(Of(*a).sd) << " | " << F(PairedT(*a, *b), 2) << " |\n";
    }
  md << "\n![one-step transfer](qreuse-one-step.png)\n\n![two-step transfer](qreuse-two-step.png)\n\n"
     << "![strong transfer and simulator](qreuse-strong-sim.png)\n\n";
  md << "## The paper's findings beside ours\n\n"
     << "- Paper: transfer from SOURCE to TARGET helps throughout, on the robot (Fig. 5a) and in simulation with "
        "99 % significance (Fig. 6a); strong transfer is still positive (Fig. 5b, 6b).\n"
     << "- Paper: of the one-step transfers (Fig. 8), TARGET_SIM gives the biggest early improvement, SOURCE_SIM "
        "beats SOURCE_ROB; all end similar and far above no prior information.\n"
     << "- Paper: two-step transfers (Fig. 9) boost early episodes and plateau similar to one-step ones (Fig. 10).\n"
     << Reading(s, conds) << "\n"
     << "Negotiation times (negotiate call until the agreed mapping):";
  for (const auto& c : conds)
    if (!c.target.source.empty()) md << " " << c.key << " " << F(c.negotiate_s, 3) << " s;";
  md << "\n";
  std::ofstream(s.out + "/qreuse.md") << md.str();

  // Plot data: one file per condition (episode, mean, sd); strong transfer shifted.
  for (const auto& c : conds) {
    std::ofstream d(s.workdir + "/" + c.key + ".dat");
    for (size_t i = 0; i < c.curve.episodes.size(); i++) {
      const Stat st = Of(c.curve.reward[i]);
      d << c.curve.episodes[i] << " " << st.mean << " " << st.sd << " "
        << c.curve.episodes[i] + s.source_robot_episodes << "\n";
    }
  }
  // Bands (± sd) first, then the means on top, so that no band hides a line.
  using Series = std::vector<std::tuple<std::string, std::string, bool>>;  // key, title, shifted
  auto plot = [&](const Series& series) {
    std::string bands, lines;
    int color = 1;
    for (const auto& [key, title, shifted] : series) {
      const std::string f = "'" + s.workdir + "/" + key + ".dat'";
      const std::string x = shifted ? "4" : "1";
      const std::string lc = " lc " + std::to_string(color++);
      bands += f + " u " + x + ":($2-$3):($2+$3) w filledcurves fs transparent solid 0.12 noborder" + lc + " notitle, ";
      lines += f + " u " + x + ":2 w l lw 2" + lc + " t '" + title + "', ";
    }
    std::string all = bands + lines;
    return "plot " + all.substr(0, all.size() - 2) + "\n";
  };
  const std::string gp = s.workdir + "/qreuse.gp";
  std::ofstream(gp) << "set terminal png size 800,480 noenhanced\nset xlabel 'episodes'\n"
                    << "set ylabel 'running reward (25 episodes), mean and sd over seeds'\nset key bottom right\n"
                    << "set output '" << s.out << "/qreuse-one-step.png'\nset title 'One-step transfer to TARGET_ROB (Fig. 8)'\n"
                    << plot({{"scratch", "no transfer", false}, {"t1", "SOURCE_ROB", false}, {"t2", "SOURCE_SIM", false},
                             {"t3", "TARGET_SIM", false}})
                    << "set output '" << s.out << "/qreuse-two-step.png'\nset title 'Two-step transfer to TARGET_ROB (Fig. 9, 10)'\n"
                    << plot({{"scratch", "no transfer", false}, {"t4", "SOURCE_SIM > SOURCE_ROB", false},
                             {"t5", "SOURCE_SIM > TARGET_SIM", false}, {"t3", "TARGET_SIM (one step)", false}})
                    << "set output '" << s.out << "/qreuse-strong-sim.png'\nset terminal png size 1000,420 noenhanced\n"
                    << "set multiplot layout 1,2\nset title 'Strong transfer (Fig. 5b)'\n"
                    << plot({{"scratch", "no transfer", false}, {"t1", "SOURCE_ROB, shifted by its episodes", true}})
                    << "set title 'Simulator (Fig. 6a)'\n"
                    << plot({{"sim-scratch", "TARGET_SIM, no transfer", false}, {"sim-transfer", "SOURCE_SIM > TARGET_SIM", false}})
                    << "unset multiplot\n";
  if (std::system(("gnuplot '" + gp + "'").c_str()) != 0) return Status::Io("gnuplot failed on " + gp);
  return Status::Ok();
}

}  // namespace
}  // namespace rmx::repro

int main(int argc, char** argv) {
  using namespace rmx;
  repro::Settings s;
  bool quick = false;
  CLI::App app{"Q-value reuse over DDS (Barrett, Taylor & Stone 2010): Fig. 5-10"};
  app.add_option("--domain", s.domain, "DDS domain id for the daemons (must be unused on this host)")->capture_default_str();
  app.add_option("--seeds", s.seeds, "seeds (learners per daemon)")->capture_default_str()->check(CLI::Range(2, 200));
  app.add_option("--target-episodes", s.target_episodes, "TARGET_ROB episodes")->capture_default_str()->check(CLI::Range(5, 100000));
  app.add_option("--sim-target-episodes", s.sim_target_episodes, "TARGET_SIM episodes in the simulator-only pair")
      ->capture_default_str()->check(CLI::Range(5, 100000));
  app.add_option("--step", s.step, "episodes between readings of TARGET_ROB (25 must be a multiple for the table)")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--sim-step", s.sim_step, "episodes between readings in the simulator-only pair")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--source-sim-episodes", s.source_sim_episodes, "episodes of the -sim sources")->capture_default_str();
  app.add_option("--source-robot-episodes", s.source_robot_episodes, "episodes of SOURCE_ROB")->capture_default_str();
  app.add_option("--workdir", s.workdir, "configs, stores, logs, plot data")->capture_default_str();
  app.add_option("--out", s.out, "where qreuse.md and the PNGs go")->capture_default_str();
  app.add_flag("--quick", quick, "3 seeds, short runs (a smoke test, not the report)");
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    s.seeds = 3;
    s.target_episodes = 50;
    s.sim_target_episodes = 50;
    s.source_sim_episodes = 100;
    s.source_robot_episodes = 25;
    s.sim_step = 5;
  }
  s.command_line = "build/bin/repro-qreuse";
  for (int i = 1; i < argc; i++) s.command_line += std::string(" ") + argv[i];
  std::filesystem::remove_all(s.workdir);
  auto team = tools::Team::Create(s.domain, s.workdir);
  if (!team.ok()) return std::fprintf(stderr, "repro-qreuse: %s\n", team.status().ToString().c_str()), 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto fail = [](const std::string& what, const Status& st) {
    std::fprintf(stderr, "repro-qreuse: %s: %s\n", what.c_str(), st.ToString().c_str());
    return 1;
  };
  // Sources, in dependency order.
  const std::vector<std::pair<repro::RobotSpec, int>> sources = {
      {{"source-sim", "arm2-sim", "", s.source_sim_episodes, true}, 0},
      {{"source-rob", "arm2-robot", "", s.source_robot_episodes, true}, 0},
      {{"target-sim", "arm4-sim", "", s.source_sim_episodes, true}, 0},
      {{"source-rob-2", "arm2-robot", "source-sim", s.source_robot_episodes, true}, 1},
      {{"target-sim-2", "arm4-sim", "source-sim", s.source_sim_episodes, true}, 1},
  };
  for (const auto& [spec, depth] : sources) {
    const auto ts = std::chrono::steady_clock::now();
    Status st = repro::PrepareSource(**team, s, spec, depth);
    if (!st.ok()) return fail(spec.id, st);
    std::printf("source %s: %d episodes x %d seeds in %.0f s\n", spec.id.c_str(), spec.episodes, s.seeds,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count());
    std::fflush(stdout);
  }
  std::vector<repro::Condition> conds = {
      {"scratch", "no transfer", {"tr-scratch", "arm4-robot", "", s.target_episodes}, 0, {}, 0},
      {"t1", "1: SOURCE_ROB", {"tr-1", "arm4-robot", "source-rob", s.target_episodes}, 1, {}, 0},
      {"t2", "2: SOURCE_SIM", {"tr-2", "arm4-robot", "source-sim", s.target_episodes}, 1, {}, 0},
      {"t3", "3: TARGET_SIM", {"tr-3", "arm4-robot", "target-sim", s.target_episodes}, 1, {}, 0},
      {"t4", "4: SOURCE_SIM → SOURCE_ROB", {"tr-4", "arm4-robot", "source-rob-2", s.target_episodes}, 2, {}, 0},
      {"t5", "5: SOURCE_SIM → TARGET_SIM", {"tr-5", "arm4-robot", "target-sim-2", s.target_episodes}, 2, {}, 0},
      {"sim-scratch", "TARGET_SIM, no transfer", {"ts-scratch", "arm4-sim", "", s.sim_target_episodes, false, s.sim_step}, 0, {}, 0},
      {"sim-transfer", "TARGET_SIM from SOURCE_SIM", {"ts-transfer", "arm4-sim", "source-sim", s.sim_target_episodes, false, s.sim_step}, 1, {}, 0},
  };
  double conds_s = 0;
  for (size_t i = 0; i < conds.size(); i++) {
    auto& c = conds[i];
    const auto ts = std::chrono::steady_clock::now();
    auto curve = repro::RunTarget(**team, s, c.target, c.depth, &c.negotiate_s);
    if (!curve.ok()) return fail(c.key, curve.status());
    c.curve = std::move(curve).value();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Time left: the mean time of the conditions run so far, times those still to run.
    const double cond_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    conds_s += cond_s;
    std::printf("condition %zu of %zu (%s): %.0f s; at episode %d running reward %.1f (elapsed %.0f s, ~%.0f s left)\n",
                i + 1, conds.size(), c.key.c_str(), cond_s, c.curve.episodes.back(),
                repro::Of(c.curve.reward.back()).mean, el, conds_s / double(i + 1) * double(conds.size() - i - 1));
    std::fflush(stdout);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Status w = repro::Write(s, conds, seconds);
  if (!w.ok()) return fail("report", w);
  std::printf("wrote %s/qreuse.md\n", s.out.c_str());
  return 0;
}
