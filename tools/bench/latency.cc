// Small samples: a membership published by robot A (this process, a real net::Bus) until rmxd B has
// stored it (its memberships_received counter moves, read by polling B's stats verb), next to
// ddsperf ping-pong median / 2; and a burst of memberships until B has stored them all.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>

#include "bench/bench.h"
#include "bench/ddsperf.h"
#include "common/team.h"
#include "core/cbor.h"
#include "net/bus.h"

namespace rmx::bench {
namespace {

using Clock = std::chrono::steady_clock;

// Robot A's side: only notices B's Announce.
class Seen : public net::BusHandler {
 public:
  bool Wait(const std::string& robot, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, timeout, [&] { return seen_.count(robot) > 0; });
  }
  void OnAnnounce(net::AnnounceMsg&& m) override {
    std::lock_guard<std::mutex> lock(mu_);
    seen_.insert(m.robot_id);
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::set<std::string> seen_;
};

Result<uint64_t> Counter(tools::Team& team, const std::string& robot, const std::string& name) {
  RMX_ASSIGN_OR_RETURN(core::Json s, team.Call(robot, "stats", core::Json::object(), std::chrono::milliseconds(5000)));
  const auto& c = s["counters"];
  return c.contains(name) ? c[name].get<uint64_t>() : 0;
}

double Us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

}  // namespace

Status RunLatency(const BenchOptions& o) {
  Seen seen;
  // A's Bus first: the Team's client in this process then shares its domain and config.
  RMX_ASSIGN_OR_RETURN(auto bus, net::Bus::Open({"bench-a", o.domain, o.dds_config, 2000}, &seen));
  RMX_ASSIGN_OR_RETURN(auto team, tools::Team::Create(o.domain, o.workdir + "/latency"));
  core::Json cfg = {{"robot_id", "bench-b"}, {"log_level", "warn"}};
  if (!o.dds_config.empty()) cfg["dds_config"] = o.dds_config;
  RMX_RETURN_IF_ERROR(team->Start(cfg));
  if (!seen.Wait("bench-b", std::chrono::seconds(10))) return Status::Timeout("bench-b's announce never arrived");
  RMX_RETURN_IF_ERROR(bus->Announce({"bench-a", "rmx-bench", net::kProtocolVersion, 1, core::ToCbor(core::Json::object())}));
  RMX_RETURN_IF_ERROR(team->WaitUntil(
      [&] {
        auto p = team->Call("bench-b", "peers");
        if (!p.ok()) return false;
        for (const auto& peer : (*p)["peers"])
          if (peer["robot_id"] == "bench-a" && peer["alive"].get<bool>()) return true;
        return false;
      },
      std::chrono::seconds(10), "bench-b to see bench-a"));
  const core::Bytes body = core::ToCbor({{"names", {"color:red", "color:green"}}, {"domain", "color.rgb"}});
  long seq = 0;
  auto membership = [&] {
    return net::MembershipMsg{"bench-a", "ctx-" + std::to_string(seq++), 0, {0.75, 0.25}, body};
  };

  Note("latency: membership A -> stored by rmxd B (upper bound: one stats poll), ddsperf ping-pong median/2, "
       "stats verb round trip");
  const int samples = o.smoke ? 5 : 50;
  // Three measurements of o.repeats cases each: memberships one by one, ddsperf, bursts.
  tools::Progress progress("latency case", 3 * o.repeats);
  BenchOptions so = o;
  so.progress = &progress;
  const std::string of_n = "/" + std::to_string(o.repeats);
  std::vector<double> lat, rtt;
  for (int r = 0; r < samples * o.repeats; r++) {
    if (r % samples == 0) progress.Next("memberships one by one, repeat " + std::to_string(r / samples + 1) + of_n);
    RMX_ASSIGN_OR_RETURN(uint64_t before, Counter(*team, "bench-b", "memberships_received"));
    const auto t0 = Clock::now();
    RMX_RETURN_IF_ERROR(bus->PublishMembership(membership()));
    for (;;) {
      const auto p0 = Clock::now();
      RMX_ASSIGN_OR_RETURN(uint64_t now, Counter(*team, "bench-b", "memberships_received"));
      rtt.push_back(Us(Clock::now() - p0));
      if (now > before) break;
      if (Clock::now() - t0 > std::chrono::seconds(10)) return Status::Timeout("membership not stored within 10 s");
    }
    lat.push_back(Us(Clock::now() - t0));
  }
  Report(so, "latency", "membership A->stored by B", Summarize(lat), "us");
  Report(so, "latency", "stats verb round trip", Summarize(rtt), "us");
  std::vector<double> dds;
  for (int r = 0; r < o.repeats; r++) {
    progress.Next("ddsperf ping-pong, repeat " + std::to_string(r + 1) + of_n);
    RMX_ASSIGN_OR_RETURN(double us, DdsperfRoundTripMedianUs(o, o.smoke ? 2 : 3));
    dds.push_back(us / 2);
  }
  Report(so, "latency", "ddsperf ping-pong median/2", Summarize(dds), "us");

  const int burst = o.smoke ? 200 : 2000;
  std::vector<double> rate;
  for (int r = 0; r < o.repeats; r++) {
    progress.Next("burst of " + std::to_string(burst) + " memberships, repeat " + std::to_string(r + 1) + of_n);
    RMX_ASSIGN_OR_RETURN(uint64_t before, Counter(*team, "bench-b", "memberships_received"));
    const auto t0 = Clock::now();
    for (int i = 0; i < burst; i++) RMX_RETURN_IF_ERROR(bus->PublishMembership(membership()));
    uint64_t got = before;
    RMX_RETURN_IF_ERROR(team->WaitUntil(
        [&] {
          auto c = Counter(*team, "bench-b", "memberships_received");
          got = c.ok() ? *c : got;
          return got >= before + uint64_t(burst);
        },
        std::chrono::seconds(120), std::to_string(burst) + " memberships on bench-b"));
    rate.push_back(burst / std::chrono::duration<double>(Clock::now() - t0).count());
  }
  Report(so, "latency", "memberships stored/s (burst " + std::to_string(burst) + ")", Summarize(rate), "1/s");
  progress.Finish();
  return Status::Ok();
}

}  // namespace rmx::bench
