// The paper's findings beside ours (computed), docs/results/qreuse.json, and the plots.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <tuple>

#include "repro.h"

namespace rmx::repro {
namespace {

std::string F(double v, int d = 1) { return tools::Fixed(v, d); }

double Mean(const std::vector<double>& v) { return tools::Summarise(v).mean; }

// Transfers significantly above scratch at episode e (window w), by Welch's test at level alpha.
int Above(const std::vector<Condition>& conds, int e, int w, double alpha) {
  const Condition* scratch = Find(conds, "scratch");
  int n = 0;
  for (const char* k : {"t1", "t2", "t3", "t4", "t5"}) {
    const Condition* c = Find(conds, k);
    if (!c || !scratch) continue;
    const auto a = c->curve.At(e, w), b = scratch->curve.At(e, w);
    const auto [t, df] = tools::WelchT(a, b);
    n += t > 0 && tools::TwoSidedP(t, df) < alpha;
  }
  return n;
}

}  // namespace

std::string Findings(const Settings& s, const std::vector<Condition>& conds) {
  auto m = [&](const char* k, int e, int w) { const Condition* c = Find(conds, k); return c ? Mean(c->curve.At(e, w)) : NAN; };
  const int end = s.paper_robot_episodes;
  std::ostringstream o;
  o << "## The paper's findings beside ours\n\n"
    << "- Paper: transfer from SOURCE to TARGET helps throughout, on the robot (Fig. 5a) and in simulation with "
       "99 % significance (Fig. 6a); strong transfer is still positive (Fig. 5b, 6b).\n"
    << "- Paper: of the one-step transfers (Fig. 8), TARGET_SIM gives the biggest early improvement, SOURCE_SIM "
       "beats SOURCE_ROB; all end similar and far above no prior information.\n"
    << "- Paper: two-step transfers (Fig. 9) boost early episodes and plateau similar to one-step ones (Fig. 10).\n"
    << "- Ours, on the robot: " << Above(conds, 25, kRobotWindow, 0.05) << " of the 5 transfers are significantly above "
       "no transfer at episode 25 and " << Above(conds, end, kRobotWindow, 0.05) << " of 5 at episode " << end
    << " (the paper's end; Welch, 5 %); " << Above(conds, end, kRobotWindow, s.alpha) << " of 5 at 1 %. At episode "
    << s.target_episodes << " (beyond the paper): " << Above(conds, s.target_episodes, kRobotWindow, 0.05) << " of 5 at 5 %.\n";
  const double m1 = m("t1", 25, kRobotWindow), m2 = m("t2", 25, kRobotWindow), m3 = m("t3", 25, kRobotWindow);
  o << "- Ours, one-step at episode 25: TARGET_SIM " << F(m3) << ", SOURCE_SIM " << F(m2) << ", SOURCE_ROB " << F(m1)
    << " — TARGET_SIM " << (m3 > std::max(m1, m2) ? "gives" : "does not give") << " the biggest early improvement, "
    << "SOURCE_SIM " << (m2 > m1 ? "beats" : "does not beat") << " SOURCE_ROB.\n"
    << "- Ours, two-step at episode 25: SOURCE_SIM → SOURCE_ROB " << F(m("t4", 25, kRobotWindow)) << " (one step from "
       "SOURCE_ROB " << F(m1) << "), SOURCE_SIM → TARGET_SIM " << F(m("t5", 25, kRobotWindow)) << " (one step from "
       "TARGET_SIM " << F(m3) << ").\n";
  const Condition *a = Find(conds, "sim-transfer"), *b = Find(conds, "sim-scratch");
  if (a && b) {
    const auto x = a->curve.At(s.sim_target_episodes, kSimWindow), y = b->curve.At(s.sim_target_episodes, kSimWindow);
    const auto [t, df] = tools::WelchT(x, y);
    const double p = tools::TwoSidedP(t, df);
    o << "- Ours, simulator at episode " << s.sim_target_episodes << " (the asymptote claim): transfer " << F(Mean(x))
      << " vs no transfer " << F(Mean(y)) << ", Welch t = " << F(t, 2) << ", p = " << F(p, 4) << " — "
      << (p < s.alpha ? "significant" : "not significant") << " at 99 % (the paper: significant at 99 %).\n";
  }
  return o.str();
}

tools::ResultsJson ResultsOf(const Settings& s, const std::vector<Condition>& conds, double seconds) {
  tools::ResultsJson j("qreuse", "Barrett, Taylor & Stone 2010, Transfer Learning for Reinforcement Learning on a Physical Robot",
                       s.command_line, seconds);
  j.Set("alpha", s.alpha);
  for (const auto& c : conds) {
    const bool sim = c.target.task == "arm4-sim";
    const int w = sim ? kSimWindow : kRobotWindow;
    for (int e : {25, 50, 100, 200, 300, 500, 1000}) {
      if (e > c.target.episodes || e < w) continue;
      const auto v = c.curve.At(e, w);
      if (v.empty()) continue;
      j.Add(sim ? "simulator" : "TARGET_ROB", c.label + ", episode " + std::to_string(e), v, NAN,
            {{"window", w}, {"episode", e}, {"unit", "running reward"}});
    }
  }
  return j;
}

Status Plot(const Settings& s, const std::vector<Condition>& conds) {
  // Per condition: episode, mean, sd over seeds (the paper's window), and the episode shifted by
  // SOURCE_ROB's for the strong-transfer panel.
  for (const auto& c : conds) {
    const int w = c.target.task == "arm4-sim" ? kSimWindow : kRobotWindow;
    std::ofstream d(s.workdir + "/" + c.key + ".dat");
    for (int e : c.curve.episodes) {
      const auto v = c.curve.At(e, w);
      if (v.empty()) continue;
      const tools::SeedSummary st = tools::Summarise(v);
      d << e << " " << st.mean << " " << st.sd << " " << e + s.source_robot_episodes << "\n";
    }
  }
  using Series = std::vector<std::tuple<std::string, std::string, bool>>;  // key, title, shifted
  auto plot = [&](const Series& series) {
    std::string bands, lines;
    int color = 1;
    for (const auto& [key, title, shifted] : series) {
      const std::string f = "'" + s.workdir + "/" + key + ".dat'", x = shifted ? "4" : "1";
      const std::string lc = " lc " + std::to_string(color++);
      bands += f + " u " + x + ":($2-$3):($2+$3) w filledcurves fs transparent solid 0.12 noborder" + lc + " notitle, ";
      lines += f + " u " + x + ":2 w l lw 2" + lc + " t '" + title + "', ";
    }
    const std::string all = bands + lines;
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
                    << "set title 'Simulator (Fig. 6a), 50-episode window'\nset ylabel 'running reward (50 episodes)'\n"
                    << plot({{"sim-scratch", "TARGET_SIM, no transfer", false}, {"sim-transfer", "SOURCE_SIM > TARGET_SIM", false}})
                    << "unset multiplot\n";
  if (std::system(("gnuplot '" + gp + "'").c_str()) != 0) return Status::Io("gnuplot failed on " + gp);
  return Status::Ok();
}

}  // namespace rmx::repro
