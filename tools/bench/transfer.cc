// Model transfer: rmx-inject (robot A) publishes K synthetic property models of one size; rmxd B
// verifies, validates and stores them. Two figures per burst: the whole burst, bytes / (last stored_at
// on B - first write on A), and its sustained rate, the same after the first fifth of the models was
// committed (rates.h; ddsperf's figure also leaves out its start). Whole (rmx/Model) and, from 1 MiB,
// chunked (rmx/ModelManifest + rmx/Chunk, distinct content so nothing is reused), next to ddsperf's
// throughput for the same sample size and Cyclone config, measured in the same run. The sender's own
// write rate (rmx-inject's writes, before acks) is printed too: it tells a slow sender from a slow receiver.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <nlohmann/json.hpp>

#include "bench/bench.h"
#include "bench/child.h"
#include "bench/ddsperf.h"
#include "bench/rates.h"
#include "common/team.h"

namespace rmx::bench {
namespace {

struct Size {
  const char* name;
  size_t bytes;
};

struct Burst {
  double mbs = 0;                    // whole burst: first write on A to last commit on B
  std::optional<double> sustained;   // after the warm-up (nullopt: too few commit batches to tell)
  double write_mbs = 0;              // A's writes alone
};

// One burst of `count` models of `bytes` each.
Result<Burst> RmxBurst(const BenchOptions& o, tools::Team& team, const std::string& robot, const std::string& learner,
                        size_t bytes, int count, bool chunked) {
  const std::string cfg = CycloneConfigPath(o);
  std::vector<std::string> argv = {tools::BinDir() + "/rmx-inject", "--domain", std::to_string(o.domain), "--owner",
                                   "bench-a", "--learner", learner, "--payload-bytes", std::to_string(bytes), "--count",
                                   std::to_string(count), "--wait-for", robot, "--timeout-ms", "180000", "--json", "1",
                                   "--dds-config", cfg};
  // Fresh content every burst: nothing can be reused from an earlier one.
  static uint64_t seed = 1;
  argv.insert(argv.end(), {"--seed", std::to_string(seed)});
  seed += uint64_t(count);
  if (chunked) argv.insert(argv.end(), {"--chunked", "--linger-ms", "5000"});
  RMX_ASSIGN_OR_RETURN(Child inject, Child::Spawn(argv, {}, o.workdir + "/inject.txt"));
  RMX_ASSIGN_OR_RETURN(int rc, inject.Wait(std::chrono::minutes(5)));
  if (rc != 0) return Status::Internal("rmx-inject exited with " + std::to_string(rc) + ":\n" + inject.Output());
  const std::string out = inject.Output();
  const auto brace = out.rfind('{');
  if (brace == std::string::npos) return Status::Internal("rmx-inject printed no timing:\n" + out);
  const core::Json t = core::Json::parse(out.substr(brace), nullptr, false);
  if (t.is_discarded()) return Status::Internal("rmx-inject printed bad timing:\n" + out);
  const double start_ms = t["start_us"].get<double>() / 1000.0;
  const double sent = t["bytes"].get<double>();
  // Wait until B holds all of them (its counter), then read when each was committed.
  std::vector<double> committed;
  RMX_RETURN_IF_ERROR(team.WaitUntil(
      [&] {
        auto r = team.Call(robot, "models", {{"peer", "bench-a"}}, std::chrono::milliseconds(30000));
        if (!r.ok()) return false;
        committed.clear();
        for (const auto& m : (*r)["models"]) {
          const std::string l = m["learner"];
          if (l.rfind(learner, 0) == 0) committed.push_back(m["stored_at_ms"].get<double>());
        }
        return int(committed.size()) == count;
      },
      std::chrono::minutes(3), std::to_string(count) + " models on " + robot));
  const double end_ms = *std::max_element(committed.begin(), committed.end());
  if (end_ms < start_ms) return Status::Internal("models were stored before they were sent (a stale store?)");
  // stored_at_ms has millisecond resolution: never report a burst shorter than one millisecond.
  const double ms = std::max(1.0, end_ms - start_ms);
  Burst b;
  b.mbs = sent / (ms / 1000.0) / 1e6;
  if (auto per_ms = SustainedBytesPerMs(committed, sent / count)) b.sustained = *per_ms * 1000.0 / 1e6;
  // A chunked burst only offers its models; there are no writes of whole samples to time.
  if (!chunked && t.contains("written_us"))
    b.write_mbs = sent / std::max(1.0, t["written_us"].get<double>() - t["start_us"].get<double>());
  return b;
}

}  // namespace

Status RunTransfer(const BenchOptions& o) {
  std::vector<Size> sizes = {{"64KB", 64 << 10}, {"1MB", 1 << 20}, {"16MB", 16 << 20}, {"64MB", 64 << 20},
                             {"128MB", size_t(128) << 20}};
  if (o.smoke) sizes.resize(2);
  if (!o.sizes.empty())
    sizes.erase(std::remove_if(sizes.begin(), sizes.end(),
                               [&](const Size& s) { return std::find(o.sizes.begin(), o.sizes.end(), s.name) == o.sizes.end(); }),
                sizes.end());
  // Models up to 16 MB go in bursts of 128 MB: long enough (over a second here) for a sustained rate
  // from many commit batches; larger ones are a burst of one.
  const size_t burst_bytes = o.smoke ? (4 << 20) : (128 << 20);
  // A store left by an earlier run in the same workdir would already hold the models: start empty.
  std::error_code ec;
  std::filesystem::remove_all(o.workdir + "/transfer", ec);
  RMX_ASSIGN_OR_RETURN(auto team, tools::Team::Create(o.domain, o.workdir + "/transfer"));
  Note("transfer: rmx-inject -> rmxd (verify, validate, store) vs ddsperf pub/sub, Cyclone config " +
       CycloneConfigPath(o));
  tools::Progress progress("transfer case", int(sizes.size()) * o.repeats);
  BenchOptions so = o;
  so.progress = &progress;
  for (const Size& sz : sizes) {
    const int count = int(std::max<size_t>(1, burst_bytes / sz.bytes));
    const std::string robot = std::string("bench-b-") + sz.name;
    core::Json cfg = {{"robot_id", robot}, {"merge", {{"policy", "off"}}}, {"log_level", "warn"}};
    if (!o.dds_config.empty()) cfg["dds_config"] = o.dds_config;
    RMX_RETURN_IF_ERROR(team->Start(cfg));
    std::vector<double> rmx, dds, ratio, chunked, chunked_ratio, sustained, sustained_ratio, writes;
    const bool try_chunked = sz.bytes >= (1 << 20);  // rmxd's default transfer.chunked_min_bytes
    for (int r = 0; r < o.repeats; r++) {
      progress.Next(std::string(sz.name) + ", repeat " + std::to_string(r + 1) + "/" + std::to_string(o.repeats));
      auto whole = RmxBurst(o, *team, robot, "r" + std::to_string(r) + "-", sz.bytes, count, false);
      if (!whole.ok()) return whole.status().Annotate(std::string("rmx transfer ") + sz.name);
      if (try_chunked) {
        auto c = RmxBurst(o, *team, robot, "c" + std::to_string(r) + "-", sz.bytes, count, true);
        if (!c.ok()) return c.status().Annotate(std::string("rmx chunked transfer ") + sz.name);
        chunked.push_back(c->mbs);
      }
      auto d = DdsperfThroughput(o, sz.bytes, o.smoke ? 2 : (sz.bytes >= (size_t(64) << 20) ? 8 : 4));
      if (!d.ok()) return d.status().Annotate(std::string("ddsperf ") + sz.name);
      rmx.push_back(whole->mbs);
      writes.push_back(whole->write_mbs);
      dds.push_back(*d);
      ratio.push_back(whole->mbs / *d);
      if (whole->sustained) {
        sustained.push_back(*whole->sustained);
        sustained_ratio.push_back(*whole->sustained / *d);
      }
      if (try_chunked) chunked_ratio.push_back(chunked.back() / *d);
    }
    RMX_RETURN_IF_ERROR(team->Stop(robot));
    Report(so, "transfer", std::string("rmx ") + sz.name + " x" + std::to_string(count), Summarize(rmx), "MB/s");
    Report(so, "transfer", std::string("ddsperf ") + sz.name, Summarize(dds), "MB/s");
    Report(so, "transfer", std::string("ratio ") + sz.name, Summarize(ratio), "rmx/ddsperf");
    if (!sustained.empty()) {
      Report(so, "transfer", std::string("rmx sustained ") + sz.name, Summarize(sustained), "MB/s");
      Report(so, "transfer", std::string("ratio sustained ") + sz.name, Summarize(sustained_ratio), "rmx/ddsperf");
    }
    Report(so, "transfer", std::string("rmx-inject writes ") + sz.name, Summarize(writes), "MB/s");
    if (try_chunked) {
      Report(so, "transfer", std::string("rmx chunked ") + sz.name + " x" + std::to_string(count), Summarize(chunked), "MB/s");
      Report(so, "transfer", std::string("ratio chunked ") + sz.name, Summarize(chunked_ratio), "rmx/ddsperf");
    }
  }
  progress.Finish();
  return Status::Ok();
}

}  // namespace rmx::bench
