// repro-replay: ENSGENDEL (Szadkowski et al. 2020) between two rmxd processes over DDS; writes
// docs/results/replay.md and replay-*.png. See repro.h for the parts.
//
//   build/bin/repro-replay                    # the full run of the report (>= 10 seeds)
//   build/bin/repro-replay --quick            # 2 seeds, ADD and INC, no digits: a smoke test
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "repro.h"
#include "sim/hexapod.h"

int main(int argc, char** argv) {
  using namespace rmx;
  repro::Settings s;
  s.scenarios = sim::ScenarioNames();
  bool quick = false, no_dds = false;
  CLI::App app{"ENSGENDEL reproduction over DDS (Szadkowski et al. 2020): Table I, Fig. 4, digits"};
  app.add_option("--domain", s.domain, "DDS domain id for the daemons (must be unused on this host)")->capture_default_str();
  app.add_option("--seeds", s.seeds, "seeds per scenario")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--digit-seeds", s.digit_seeds, "seeds for the digits")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--scenarios", s.scenarios, "scenarios to run")->delimiter(',')->check(CLI::IsMember(sim::ScenarioNames()));
  app.add_option("--workdir", s.workdir, "configs, stores, logs, plot data")->capture_default_str();
  app.add_option("--out", s.out, "where replay.md and the PNGs go")->capture_default_str();
  app.add_option("--digits-png", s.digits_png, "opencv-doc's digits.png")->capture_default_str();
  app.add_option("--steps-per-patch", s.steps_per_patch, "camera frames per fabric patch")
      ->capture_default_str()
      ->check(CLI::Range(5, 100000));
  app.add_option("--epochs", s.epochs, "M, the learner's epochs per UPDATE")->capture_default_str()->check(CLI::Range(1, 10000));
  app.add_flag("--no-digits", [&](int64_t) { s.digits = false; }, "skip the digits");
  app.add_flag("--no-terrain", [&](int64_t) { s.scenarios.clear(); }, "skip the hexapod scenarios");
  app.add_flag("--no-dds", no_dds, "in process only (no daemons; the DDS columns stay empty)");
  app.add_flag("--quick", quick, "2 seeds, ADD and INC, no digits (a smoke test, not the report)");
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    s.seeds = 2;
    s.scenarios = {"ADD", "INC"};
    s.digits = false;
  }
  s.dds = !no_dds;
  s.command_line = "build/bin/repro-replay";
  for (int i = 1; i < argc; i++) s.command_line += std::string(" ") + argv[i];

  const auto t0 = std::chrono::steady_clock::now();
  // One step per target/source pair run: every scenario's seeds, then the digits' seeds.
  tools::Progress progress("pair run", int(s.scenarios.size()) * s.seeds + (s.digits ? s.digit_seeds : 0));
  s.progress = &progress;
  auto terrain = repro::RunTerrain(s);
  if (!terrain.ok()) {
    std::fprintf(stderr, "repro-replay: %s\n", terrain.status().ToString().c_str());
    return 1;
  }
  repro::DigitsOutcome digits;
  if (s.digits) {
    digits = repro::RunDigits(s);
    if (!digits.status.ok()) std::fprintf(stderr, "repro-replay: digits: %s\n", digits.status.ToString().c_str());
  } else {
    digits.status = Status::FailedPrecondition("skipped (--no-digits or --quick)");
  }
  progress.Finish();
  s.progress = nullptr;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Status w = repro::WriteReport(s, *terrain, digits, seconds);
  if (!w.ok()) {
    std::fprintf(stderr, "repro-replay: %s\n", w.ToString().c_str());
    return 1;
  }
  return s.digits && !digits.status.ok() ? 1 : 0;
}
