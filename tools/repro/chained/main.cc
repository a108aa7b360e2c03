// repro-chained: chained learning (Potnis 2018) over DDS between separate rmxd processes; writes
// docs/results/chained.md and chained-*.png. See repro.h.
//
//   build/bin/repro-chained           # the report: both data sets, three camera arrangements
//   build/bin/repro-chained --quick   # smaller sets: a smoke test, not the report
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "repro.h"

int main(int argc, char** argv) {
  using namespace rmx;
  repro::Settings s;
  std::vector<std::string> only = {"colours", "digits"};
  CLI::App app{"Chained learning reproduction over DDS (Potnis 2018)"};
  app.add_option("--first-domain", s.first_domain, "first of six DDS domain ids (must be unused on this host)")
      ->capture_default_str()->check(CLI::Range(0, 226));
  app.add_option("--workdir", s.workdir, "data sets, configs, stores, logs")->capture_default_str();
  app.add_option("--out", s.out, "where chained.md and the PNGs go")->capture_default_str();
  app.add_option("--data-sets", only, "data sets to run")->delimiter(',')->check(CLI::IsMember({"colours", "digits"}));
  app.add_flag("--quick", s.quick, "smaller data sets (a smoke test, not the report)");
  CLI11_PARSE(app, argc, argv);
  s.command_line = "build/bin/repro-chained";
  for (int i = 1; i < argc; i++) s.command_line += std::string(" ") + argv[i];

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<repro::DataSet> sets;
  for (const auto& name : only) {
    auto d = name == "colours" ? repro::MakeColours(s) : repro::MakeDigits(s);
    if (!d.ok()) {
      std::fprintf(stderr, "repro-chained: %s: %s\n", name.c_str(), d.status().ToString().c_str());
      return 1;
    }
    sets.push_back(std::move(d).value());
  }
  std::vector<repro::RunResult> runs;
  int domain = s.first_domain;
  bool failed = false;
  const auto& arrangements = repro::Arrangements();
  // One step per chain run (data set x camera arrangement) with the time left, and each run's lines
  // above it, on stderr; stdout gets where the report went.
  tools::Progress progress("chain run", int(sets.size() * arrangements.size()));
  s.progress = &progress;
  char buf[256];
  for (const auto& d : sets)
    for (const auto& a : arrangements) {
      progress.Next(d.name + ", " + a.name);
      std::snprintf(buf, sizeof buf, "%s, %s (domain %d)", d.name.c_str(), a.name.c_str(), domain);
      repro::Say(s, buf);
      runs.push_back(repro::RunChain(s, d, a, domain++));
      const auto& r = runs.back();
      if (!r.status.ok()) {
        failed = true;
        repro::Say(s, "repro-chained: " + d.name + " " + a.name + ": " + r.status.ToString());
        continue;
      }
      for (const auto& h : r.chain) {
        std::snprintf(buf, sizeof buf, "  %s depth %d: accuracy %.3f F1 %.3f", h.robot.c_str(), h.depth, h.accuracy, h.f1);
        repro::Say(s, buf);
      }
      std::snprintf(buf, sizeof buf, "  robot-n (non-co-located): accuracy %.3f F1 %.3f", r.direct.accuracy, r.direct.f1);
      repro::Say(s, buf);
    }
  progress.Finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Status w = repro::WriteReport(s, sets, runs, seconds);
  if (!w.ok()) {
    std::fprintf(stderr, "repro-chained: %s\n", w.ToString().c_str());
    return 1;
  }
  std::printf("wrote %s/chained.md in %.0f s\n", s.out.c_str(), seconds);
  return failed ? 1 : 0;
}
