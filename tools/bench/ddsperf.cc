#include "bench/ddsperf.h"

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "bench/child.h"
#include "net/builtin_config.h"

namespace rmx::bench {
namespace {

constexpr double kPubStartS = 0.3;  // the publisher starts this long after the subscriber

std::map<std::string, std::string> Env(const BenchOptions& o) { return {{"CYCLONEDDS_URI", "file://" + CycloneConfigPath(o)}}; }

}  // namespace

std::string CycloneConfigPath(const BenchOptions& o) {
  if (!o.dds_config.empty()) return o.dds_config;
  const std::string path = o.workdir + "/cyclone-builtin.xml";
  std::ofstream(path) << net::BuiltinLoopbackConfig();
  return path;
}

Result<double> DdsperfThroughput(const BenchOptions& o, size_t bytes, int seconds) {
  const std::string ddsperf = Which("ddsperf");
  if (ddsperf.empty()) return Status::FailedPrecondition("ddsperf is not installed (apt-get install cyclonedds-tools)");
  const std::string dom = std::to_string(o.domain);
  RMX_ASSIGN_OR_RETURN(Child sub, Child::Spawn({ddsperf, "-i", dom, "-D", std::to_string(seconds + 3), "sub", "waitset"},
                                               Env(o), o.workdir + "/ddsperf-sub.txt"));
  std::this_thread::sleep_for(std::chrono::milliseconds(int(kPubStartS * 1000)));
  RMX_ASSIGN_OR_RETURN(Child pub, Child::Spawn({ddsperf, "-i", dom, "-D", std::to_string(seconds), "pub", "size",
                                                std::to_string(bytes)},
                                               Env(o), o.workdir + "/ddsperf-pub.txt"));
  RMX_ASSIGN_OR_RETURN(int pub_rc, pub.Wait(std::chrono::seconds(seconds + 20)));
  sub.Kill();  // the figures are in its output already
  if (pub_rc != 0) return Status::Internal("ddsperf pub exited with " + std::to_string(pub_rc) + ":\n" + pub.Output());
  // "[pid] 3.019  size 1048576 total 260 lost 0 delta 112 ..." once a second.
  static const std::regex line(R"(\]\s+([0-9.]+)\s+size\s+(\d+)\s+total\s+(\d+)\s+lost)");
  std::istringstream in(sub.Output());
  double t0 = -1, t1 = -1;
  long long n0 = 0, n1 = 0;
  for (std::string l; std::getline(in, l);) {
    if (l.find(": gone") != std::string::npos) break;  // the publisher left
    std::smatch m;
    if (!std::regex_search(l, m, line)) continue;
    const double t = std::stod(m[1]);
    const long long total = std::stoll(m[3]);
    if (total == 0) continue;
    if (t0 < 0) {
      t0 = t, n0 = total;
    } else {
      t1 = t, n1 = total;
    }
  }
  if (t1 > t0 && n1 > n0) return double(n1 - n0) * double(bytes) / (t1 - t0) / 1e6;
  // Samples so large that one report holds them all: count from when the publisher was started.
  if (t0 > kPubStartS) return double(n0) * double(bytes) / (t0 - kPubStartS) / 1e6;
  return Status::Internal("ddsperf sub reported too little data:\n" + sub.Output());
}

Result<double> DdsperfRoundTripMedianUs(const BenchOptions& o, int seconds) {
  const std::string ddsperf = Which("ddsperf");
  if (ddsperf.empty()) return Status::FailedPrecondition("ddsperf is not installed (apt-get install cyclonedds-tools)");
  const std::string dom = std::to_string(o.domain);
  RMX_ASSIGN_OR_RETURN(Child pong, Child::Spawn({ddsperf, "-i", dom, "-D", std::to_string(seconds + 3), "pong"}, Env(o),
                                                o.workdir + "/ddsperf-pong.txt"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  RMX_ASSIGN_OR_RETURN(Child ping, Child::Spawn({ddsperf, "-i", dom, "-D", std::to_string(seconds), "ping"}, Env(o),
                                                o.workdir + "/ddsperf-ping.txt"));
  RMX_ASSIGN_OR_RETURN(int rc, ping.Wait(std::chrono::seconds(seconds + 20)));
  pong.Kill();
  if (rc != 0) return Status::Internal("ddsperf ping exited with " + std::to_string(rc) + ":\n" + ping.Output());
  // "... size 12 mean 45.710us min 11.406us 50% 16.741us 90% ..." : take the last report's median.
  static const std::regex median(R"(50%\s+([0-9.]+)us)");
  std::istringstream in(ping.Output());
  double us = -1;
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (std::regex_search(l, m, median)) us = std::stod(m[1]);
  }
  if (us < 0) return Status::Internal("ddsperf ping printed no round trips:\n" + ping.Output());
  return us;
}

}  // namespace rmx::bench
