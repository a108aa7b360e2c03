// repro-traversability: traversability cost transfer by certainty (κ relation, eq. 1-3, Table 1)
// between two real rmxd processes over DDS; writes docs/results/traversability.md, .json and PNG
// plots. See repro.h.
//
//   build/bin/repro-traversability               # the report: 10 seeds at λ = 1, 5 per other λ
//   build/bin/repro-traversability --quick       # 2 seeds, 120 segments, small nets: a smoke test
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "repro.h"

namespace {

using namespace rmx;

// Every divergence with its seeds: the default first (s.seeds), then the sweep (s.sweep_seeds).
Result<std::vector<repro::Condition>> RunAll(const repro::Settings& s) {
  std::vector<repro::Condition> out;
  std::vector<std::pair<double, int>> plan = {{s.divergence, s.seeds}};
  for (double d : s.sweep)
    if (d != s.divergence) plan.emplace_back(d, s.sweep_seeds);
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& [divergence, seeds] : plan) {
    repro::Condition c;
    c.divergence = divergence;
    for (int seed = 1; seed <= seeds; seed++) {
      auto r = repro::RunSeed(s, uint64_t(seed), divergence);
      if (!r.ok()) return r.status().Annotate("divergence " + std::to_string(divergence) + " seed " + std::to_string(seed));
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("lambda %.2f seed %d of %d (%.0f s elapsed): kappa %.3f (%ld certain); Room own %.2f eq3 %.2f strict %.2f; "
                  "Chiffon own %.2f eq3 %.2f strict %.2f\n",
                  divergence, seed, seeds, el, r->kappa, r->samples, r->room.own_mse, r->room.merged_mse[0],
                  r->room.merged_mse[1], r->chiffon.own_mse, r->chiffon.merged_mse[0], r->chiffon.merged_mse[1]);
      std::fflush(stdout);
      c.runs.push_back(*r);
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  repro::Settings s;
  bool quick = false;
  CLI::App app{"Traversability cost transfer (κ relation) over DDS: Table 1 and Fig. 4, against the policies' divergence"};
  app.add_option("--domain", s.domain, "DDS domain id for the daemons (must be unused on this host)")->capture_default_str();
  app.add_option("--seeds", s.seeds, "seeds at the default divergence")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--divergence", s.divergence, "how differently the teacher measures cost (0..1)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--sweep", s.sweep, "further divergences")->delimiter(',');
  app.add_option("--sweep-seeds", s.sweep_seeds, "seeds per further divergence")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--segments", s.segments, "segments per cave area")->capture_default_str()->check(CLI::Range(20, 100000));
  app.add_option("--workdir", s.workdir, "configs, stores, logs, plot data")->capture_default_str();
  app.add_option("--out", s.out, "where traversability.md, .json and the PNGs go")->capture_default_str();
  app.add_flag("--quick", quick, "2 seeds, 120 segments, small nets, one further divergence (a smoke test)");
  CLI11_PARSE(app, argc, argv);
  if (quick) s.seeds = 2, s.segments = 120, s.small = true, s.sweep = {0}, s.sweep_seeds = 1;
  s.command_line = "build/bin/repro-traversability";
  for (int i = 1; i < argc; i++) s.command_line += std::string(" ") + argv[i];
  std::error_code ec;
  std::filesystem::create_directories(s.workdir, ec);
  const auto t0 = std::chrono::steady_clock::now();
  auto conditions = RunAll(s);
  if (!conditions.ok()) return std::fprintf(stderr, "repro-traversability: %s\n", conditions.status().ToString().c_str()), 1;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Status w = repro::WriteReport(s, *conditions, seconds);
  if (!w.ok()) return std::fprintf(stderr, "repro-traversability: %s\n", w.ToString().c_str()), 1;
  std::printf("wrote %s/traversability.md\n", s.out.c_str());
  return 0;
}
