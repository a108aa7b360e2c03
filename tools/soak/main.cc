// rmx-soak: N daemons on loopback exchanging models and memberships for a chosen time (issue 8).
// Round-robin, every --period-ms one robot ingests a small labelled batch, trains (a new model version,
// published to all) and shares a few shared-context observations (memberships to all). At the end,
// after a settling pause, it prints per daemon: resident memory after warm-up and at the end (growth),
// CPU used (% of one core), versions of every peer's model held vs published (lost / duplicated), and
// memberships held vs sent. Exit codes: 0 nothing lost, 1 something lost or a daemon died, 2 usage.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "common/team.h"

namespace {

using namespace rmx;
using tools::Json;
using Clock = std::chrono::steady_clock;

long RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(s.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; i++) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return double(utime + stime) / double(sysconf(_SC_CLK_TCK));
}

core::Dataset Batch(std::mt19937_64& rng, int rows, const std::string& context_prefix) {
  std::normal_distribution<double> n(0, 0.04);
  const char* labels[] = {"red", "green", "blue"};
  core::Dataset d;
  d.features = {"r", "g", "b"};
  d.x.resize(rows, 3);
  for (int i = 0; i < rows; i++) {
    for (int j = 0; j < 3; j++) d.x(i, j) = (j == i % 3 ? 0.85 : 0.15) + n(rng);
    d.labels.push_back(labels[i % 3]);
    if (!context_prefix.empty()) d.context_ids.push_back(context_prefix + "-" + std::to_string(i));
  }
  if (!context_prefix.empty()) d.labels.assign(size_t(rows), "");
  return d;
}

Json RobotConfig(const std::string& id) {
  return {{"robot_id", id},
          {"liveliness_lease_ms", 2000},
          {"log_level", "warn"},
          {"domains", {{"color.rgb", {"r", "g", "b"}}}},
          {"learners", {{{"name", "color"}, {"kind", "property"}, {"domain", "color.rgb"}}}},
          {"train", {{"auto", false}}},
          {"merge", {{"policy", "off"}}}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rmx-soak: daemons on loopback exchanging models and memberships for a while"};
  int robots = 10, domain = 229, period_ms = 1000, settle_s = 15, contexts = 5;
  double seconds = 600;
  std::string workdir = "/tmp/rmx-soak";
  app.add_option("--robots", robots, "daemons")->check(CLI::Range(2, 40));
  app.add_option("--seconds", seconds, "how long to run")->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain id (unused by anything else)")->check(CLI::Range(0, 230));
  app.add_option("--period-ms", period_ms, "one robot trains and observes every period")->check(CLI::Range(50, 600000));
  app.add_option("--contexts", contexts, "shared-context observations per step")->check(CLI::Range(0, 1000));
  app.add_option("--settle-s", settle_s, "pause before counting")->check(CLI::Range(0, 600));
  app.add_option("--workdir", workdir, "configs, stores and logs (created; emptied first)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::filesystem::remove_all(workdir);
  auto team = tools::Team::Create(domain, workdir);
  if (!team.ok()) return std::fprintf(stderr, "rmx-soak: %s\n", team.status().ToString().c_str()), 1;
  std::vector<std::string> ids;
  for (int i = 0; i < robots; i++) {
    char id[32];
    std::snprintf(id, sizeof id, "soak-%02d", i);
    ids.push_back(id);
    if (Status s = (*team)->Start(RobotConfig(id)); !s.ok())
      return std::fprintf(stderr, "rmx-soak: start %s: %s\n", id, s.ToString().c_str()), 1;
  }
  std::mt19937_64 rng(8);
  std::map<std::string, std::set<uint64_t>> published;  // owner -> versions it trained (and published)
  std::map<std::string, long> observed;                 // owner -> shared-context observations sent
  std::map<std::string, long> rss0, rss_max;
  std::map<std::string, double> cpu0;
  long steps = 0, step_errors = 0;
  auto step = [&](const std::string& id) {
    auto in = (*team)->Ingest(id, "color", Batch(rng, 30, ""));
    auto tr = in.ok() ? (*team)->Call(id, "train", {{"learner", "color"}}) : Result<Json>(in.status());
    if (tr.ok()) published[id].insert((*tr)["trained"][0]["version"].get<uint64_t>());
    Result<Json> ob = Json::object();
    if (contexts > 0 && tr.ok()) {
      ob = (*team)->Call(id, "observe", tools::DatasetArgs(Batch(rng, contexts, id + "-" + std::to_string(steps))));
      if (ob.ok()) observed[id] += (*ob)["observed"].get<long>();
    }
    steps++;
    if (!tr.ok() || !ob.ok()) {
      step_errors++;
      std::fprintf(stderr, "rmx-soak: step on %s: %s\n", id.c_str(), (!tr.ok() ? tr.status() : ob.status()).ToString().c_str());
    }
  };
  // Warm-up: one round, so every daemon has trained and met every peer before memory is measured.
  for (const auto& id : ids) step(id);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  for (const auto& id : ids) {
    rss0[id] = rss_max[id] = RssKb((*team)->Pid(id));
    cpu0[id] = CpuSeconds((*team)->Pid(id));
  }
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::duration<double>(seconds);
  auto next = t0;
  size_t k = 0;
  while (Clock::now() < end) {
    step(ids[k++ % ids.size()]);
    if (k % ids.size() == 0)
      for (const auto& id : ids) rss_max[id] = std::max(rss_max[id], RssKb((*team)->Pid(id)));
    next += std::chrono::milliseconds(period_ms);
    std::this_thread::sleep_until(next);
  }
  const double run_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::this_thread::sleep_for(std::chrono::seconds(settle_s));

  std::printf("rmx-soak: %d daemons, %.0f s, %ld steps (%ld failed), period %d ms, %d contexts per step\n", robots,
              run_s, steps, step_errors, period_ms, contexts);
  std::printf("%-8s %9s %9s %9s %7s %9s %9s %6s %10s %10s %8s\n", "robot", "rss0_MB", "rss_end", "growth", "cpu_%",
              "versions", "held", "lost", "duplicate", "member_in", "m_lost");
  long total_lost = 0, total_dup_versions = 0, total_member_lost = 0, died = 0;
  for (const auto& me : ids) {
    const pid_t pid = (*team)->Pid(me);
    const long rss1 = RssKb(pid);
    const double cpu = CpuSeconds(pid) - cpu0[me];
    long expected = 0, held = 0, lost = 0, dup = 0;
    for (const auto& owner : ids) {
      if (owner == me) continue;
      auto show = (*team)->Call(me, "show", {{"model", owner + "/color"}});
      std::multiset<uint64_t> versions;
      if (show.ok())
        for (const auto& h : (*show)["history"]) versions.insert(h["version"].get<uint64_t>());
      for (uint64_t v : published[owner]) {
        expected++;
        if (versions.count(v)) held++;
        else lost++;
      }
      for (uint64_t v : std::set<uint64_t>(versions.begin(), versions.end())) dup += long(versions.count(v)) - 1;
    }
    auto stats = (*team)->Call(me, "stats");
    auto maps = (*team)->Call(me, "mappings");
    long member_in = 0, member_expected = 0;
    for (const auto& owner : ids)
      if (owner != me) member_expected += observed[owner];
    if (maps.ok())
      for (const auto& p : (*maps)["peer_observations"]) member_in += p["observations"].get<long>();
    if (!stats.ok()) died++;
    const long redelivered = stats.ok() ? (*stats)["counters"].value("models_duplicate", 0L) : -1;
    std::printf("%-8s %9.1f %9.1f %9.1f %7.2f %9ld %9ld %6ld %10ld %10ld %8ld\n", me.c_str(), rss0[me] / 1024.0,
                rss1 / 1024.0, (rss1 - rss0[me]) / 1024.0, 100.0 * cpu / run_s, expected, held, lost, dup, member_in,
                member_expected - member_in);
    (void)redelivered;
    total_lost += lost;
    total_dup_versions += dup;
    total_member_lost += member_expected - member_in;
  }
  std::printf("rmx-soak: versions lost %ld, versions stored twice %ld, memberships lost %ld, daemons not answering %ld\n",
              total_lost, total_dup_versions, total_member_lost, died);
  return total_lost == 0 && total_member_lost == 0 && died == 0 && step_errors == 0 ? 0 : 1;
}
