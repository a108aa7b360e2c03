// repro-kira: Kira 2010, inter-robot transfer of object classifiers through property mappings,
// between two real rmxd processes over DDS (repro.h says what each part does).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <algorithm>
#include <filesystem>

#include "common/progress.h"
#include "repro.h"

namespace rmx::repro::kira {
namespace {

std::vector<Condition> Conditions() {
  const sim::WorldOptions w = KiraWorldOptions();
  return {{"amigobot receives from pioneer, RGB / RGB (Fig. 7)", "amigobot-rgb", true, false, true, w},
          {"amigobot receives from pioneer, HSV / RGB (Fig. 8)", "amigobot-hsv", true, true, true, w},
          {"pioneer receives from amigobot, RGB / RGB", "pioneer-rgb", false, false, false, w},
          {"pioneer receives from amigobot, RGB / HSV (Fig. 8, bottom)", "pioneer-hsv", false, true, false, w}};
}

std::string CommandLine(int argc, char** argv) {
  std::string s = "build/bin/repro-kira";
  for (int i = 1; i < argc; i++) s += std::string(" ") + argv[i];
  return s;
}

int Fail(const Status& s) {
  std::fprintf(stderr, "repro-kira: %s\n", s.ToString().c_str());
  return 1;
}

int Run(int argc, char** argv) {
  CLI::App app{"repro-kira: Kira 2010 property-mapping transfer between two rmxd processes"};
  Options o;
  app.add_option("--out", o.out, "output folder")->capture_default_str();
  app.add_option("--seeds", o.seeds_a, "seeds for (a)")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--seeds-b", o.seeds_b, "seeds for (b)")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--first-seed", o.first_seed, "the first seed of every part")->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--sweep-seeds", o.sweep_seeds, "seeds per point of (c); 0 = no sweep")->capture_default_str()->check(CLI::Range(0, 100));
  app.add_option("--domain", o.domain, "DDS domain id (and the next)")->capture_default_str()->check(CLI::Range(0, 231));
  app.add_option("--shared", o.shared_counts, "shared-instance counts for (a)")->check(CLI::Range(1, 2000));
  app.add_option("--own", o.ks, "own training instances per object for (b)")->check(CLI::Range(0, kMaxOwn));
  app.add_flag("--keep", o.keep, "keep the daemons' configs, stores and logs (in /tmp/repro-kira-PID)");
  std::vector<std::string> only;
  app.add_option("--only", only, "run only these conditions of (b): amigobot-rgb amigobot-hsv pioneer-rgb pioneer-hsv");
  CLI11_PARSE(app, argc, argv);
  std::sort(o.ks.begin(), o.ks.end());
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return Fail(Status::Io("cannot create " + o.out + ": " + ec.message()));
  o.work = "/tmp/repro-kira-" + std::to_string(getpid());
  const auto start = std::chrono::steady_clock::now();

  tools::Progress pa("(a) run", o.seeds_a * int(o.shared_counts.size()));
  auto a = RunMapping(o, [&](const std::string& what) { pa.Next(what); });
  pa.Finish();
  if (!a.ok()) return Fail(a.status());

  std::vector<Condition> conditions;
  for (const auto& c : Conditions())
    if (only.empty() || std::find(only.begin(), only.end(), c.slug) != only.end()) conditions.push_back(c);
  if (conditions.empty()) return Fail(Status::InvalidArgument("--only names no condition"));
  std::vector<ConditionResult> b;
  tools::Progress pb("(b) run", int(conditions.size()) * o.seeds_b);
  for (const auto& c : conditions) {
    b.push_back({c, {}, {}, {}, {}, {}});
    for (int seed = o.first_seed; seed < o.first_seed + o.seeds_b; seed++) {
      pb.Next(c.slug + ", seed " + std::to_string(seed));
      if (Status s = RunCondition(o, c, seed, o.ks, &b.back()); !s.ok()) return Fail(s);
    }
  }
  pb.Finish();

  std::vector<ConditionResult> sweep;
  tools::Progress pc("(c) run", int(o.sweep.size()) * o.sweep_seeds);
  for (double change : o.sweep_seeds > 0 ? o.sweep : std::vector<double>{}) {
    Condition c = Conditions()[0];
    c.world.view_change = change;
    c.ablations = false;
    c.slug = "sweep-" + std::to_string(int(100 * change));
    sweep.push_back({c, {}, {}, {}, {}, {}});
    for (int seed = o.first_seed; seed < o.first_seed + o.sweep_seeds; seed++) {
      pc.Next("view change " + std::to_string(change) + ", seed " + std::to_string(seed));
      if (Status s = RunCondition(o, c, seed, {0, 5}, &sweep.back()); !s.ok()) return Fail(s);
    }
  }
  pc.Finish();

  const double minutes = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 60;
  if (Status s = WriteReport(o, *a, b, sweep, minutes, CommandLine(argc, argv)); !s.ok()) return Fail(s);
  if (!o.keep) std::filesystem::remove_all(o.work, ec);
  std::fprintf(stderr, "report: %s/kira.md, %s/kira.json\n", o.out.c_str(), o.out.c_str());
  return 0;
}

}  // namespace
}  // namespace rmx::repro::kira

int main(int argc, char** argv) { return rmx::repro::kira::Run(argc, argv); }
