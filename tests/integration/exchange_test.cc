// Two and three rmxd processes on loopback: discovery, liveliness, model exchange, restarts.
// Each test has its own DDS domain id; every process is killed by PID when the test ends.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "integration/harness.h"

namespace rmx::test {
namespace {

bool PeerAlive(int domain, const std::string& robot, const std::string& peer, bool want_alive) {
  CmdResult r = Ctl(domain, robot, {"peers"});
  if (r.rc != 0 || !r.json.is_array()) return false;
  for (const auto& p : r.json)
    if (p["robot_id"] == peer) return p["alive"].get<bool>() == want_alive;
  return false;
}

Json FindModel(int domain, const std::string& robot, const std::string& owner) {
  CmdResult r = Ctl(domain, robot, {"models", "--peer", owner});
  if (r.rc != 0 || !r.json.is_array()) return nullptr;
  for (const auto& m : r.json)
    if (m["owner"] == owner && m["learner"] == "color") return m;
  return nullptr;
}

TEST(Exchange, TwoDaemonsListEachOtherWithinFiveSeconds) {
  const int kDomain = 101;
  TempDir dir;
  auto a = StartRmxd(dir, RobotConfig("robot-a", kDomain, dir.File("a.db")));
  auto b = StartRmxd(dir, RobotConfig("robot-b", kDomain, dir.File("b.db"), "hsv-camera"));
  const double t = WaitUntil([&] {
    return PeerAlive(kDomain, "robot-a", "robot-b", true) && PeerAlive(kDomain, "robot-b", "robot-a", true);
  }, 10);
  std::printf("measured: both daemons list each other %.2f s after start\n", t);
  ASSERT_GE(t, 0) << a->Log() << b->Log();
  EXPECT_LT(t, 5.0 * TimeScale());  // slower under a sanitizer
}

TEST(Exchange, SigkilledPeerIsShownNotAliveWithinItsLease) {
  const int kDomain = 102;
  TempDir dir;
  auto a = StartRmxd(dir, RobotConfig("robot-a", kDomain, dir.File("a.db")));  // lease 1000 ms
  auto b = StartRmxd(dir, RobotConfig("robot-b", kDomain, dir.File("b.db")));
  ASSERT_GE(WaitUntil([&] { return PeerAlive(kDomain, "robot-b", "robot-a", true); }, 10), 0) << b->Log();
  a->Signal(SIGKILL);
  const double t = WaitUntil([&] { return PeerAlive(kDomain, "robot-b", "robot-a", false); }, 15);
  std::printf("measured: SIGKILLed peer shown not alive after %.2f s (lease 1.0 s, poll step 0.1 s + rmxctl)\n", t);
  ASSERT_GE(t, 0) << b->Log();
  // The lease is 1 s; polling adds up to one rmxctl round trip and one 100 ms step (both slower
  // under a sanitizer).
  EXPECT_LT(t, 1.0 + 0.6 * TimeScale());
  CmdResult peers = Ctl(kDomain, "robot-b", {"peers"});
  EXPECT_EQ(peers.json[0]["gone"], "lost");
}

// rmxd re-executes itself once with glibc's huge-page tunable (core::UseHugePagesForMalloc): it must
// stay the same process to whoever started it (same PID, named rmxd) and answer as usual.
TEST(Exchange, RmxdRunsWithHugePagesUnderItsOwnPidAndName) {
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(thp, modes);
  if (modes.find("[always]") == std::string::npos && modes.find("[madvise]") == std::string::npos)
    GTEST_SKIP() << "the kernel offers no transparent huge pages ('" << modes << "'): rmxd does not re-execute";
  if (const char* off = std::getenv("RMX_MALLOC_HUGEPAGES"); off && std::string(off) == "0")
    GTEST_SKIP() << "RMX_MALLOC_HUGEPAGES=0 is set";
  const int kDomain = 106;
  TempDir dir;
  auto a = StartRmxd(dir, RobotConfig("robot-a", kDomain, dir.File("a.db")));
  ASSERT_GE(WaitUntil([&] { return Ctl(kDomain, "robot-a", {"stats"}).rc == 0; }, 10), 0) << a->Log();
  std::ifstream comm("/proc/" + std::to_string(a->pid()) + "/comm");
  std::string name;
  std::getline(comm, name);
  EXPECT_EQ(name, "rmxd");
  std::ifstream environ("/proc/" + std::to_string(a->pid()) + "/environ");
  const std::string env((std::istreambuf_iterator<char>(environ)), std::istreambuf_iterator<char>());
  EXPECT_NE(env.find("glibc.malloc.hugetlb="), std::string::npos);  // ours, or the user's own value
}

TEST(Exchange, CleanShutdownIsSeenAsLeaving) {
  const int kDomain = 103;
  TempDir dir;
  auto a = StartRmxd(dir, RobotConfig("robot-a", kDomain, dir.File("a.db")));
  auto b = StartRmxd(dir, RobotConfig("robot-b", kDomain, dir.File("b.db")));
  ASSERT_GE(WaitUntil([&] { return PeerAlive(kDomain, "robot-b", "robot-a", true); }, 10), 0);
  a->Signal(SIGTERM);
  EXPECT_EQ(a->Wait(10), 0) << a->Log();
  const double t = WaitUntil([&] { return PeerAlive(kDomain, "robot-b", "robot-a", false); }, 5);
  ASSERT_GE(t, 0);
  EXPECT_EQ(Ctl(kDomain, "robot-b", {"peers"}).json[0]["gone"], "left");
  EXPECT_NE(a->Log().find("shut down"), std::string::npos);
}

TEST(Exchange, ModelArrivesWithSameVersionAndBytesAndSurvivesRestarts) {
  const int kDomain = 104;
  TempDir dir;
  const Json ca = RobotConfig("robot-a", kDomain, dir.File("a.db"));
  const Json cb = RobotConfig("robot-b", kDomain, dir.File("b.db"), "hsv-camera");
  auto a = StartRmxd(dir, ca);
  auto b = StartRmxd(dir, cb);
  Json on_b;
  ASSERT_GE(WaitUntil([&] { return !(on_b = FindModel(kDomain, "robot-b", "robot-a")).is_null(); }, 10), 0)
      << a->Log() << b->Log();
  const Json on_a = FindModel(kDomain, "robot-a", "robot-a");
  ASSERT_FALSE(on_a.is_null());
  EXPECT_EQ(on_b["version"], on_a["version"]);
  EXPECT_EQ(on_b["bytes"], on_a["bytes"]);
  EXPECT_EQ(on_b["checksum"], on_a["checksum"]);
  EXPECT_EQ(on_b["status"], "received");
  EXPECT_EQ(on_a["status"], "own");

  // Restarting A republishes the same version: B holds exactly one version of A's model.
  a->Signal(SIGTERM);
  ASSERT_EQ(a->Wait(10), 0);
  a = StartRmxd(dir, ca);
  ASSERT_GE(WaitUntil([&] { return PeerAlive(kDomain, "robot-b", "robot-a", true); }, 10), 0);
  ASSERT_GE(WaitUntil([&] {
    CmdResult s = Ctl(kDomain, "robot-b", {"stats"});
    return s.rc == 0 && s.json["counters"].value("models_duplicate", 0) >= 1;
  }, 10), 0) << b->Log();
  const Json after = FindModel(kDomain, "robot-a", "robot-a");
  EXPECT_EQ(after["version"], on_a["version"]);
  EXPECT_EQ(after["checksum"], on_a["checksum"]);
  CmdResult hist = Ctl(kDomain, "robot-b", {"show", "robot-a/color"});
  ASSERT_EQ(hist.rc, 0) << hist.err;
  EXPECT_EQ(hist.json["history"].size(), 1u);

  // Restarting B (after a crash, with A gone) keeps what it had received.
  a->Signal(SIGTERM);
  ASSERT_EQ(a->Wait(10), 0);
  b->Signal(SIGKILL);
  b->Wait(5);
  b = StartRmxd(dir, cb);
  Json kept;
  ASSERT_GE(WaitUntil([&] { return !(kept = FindModel(kDomain, "robot-b", "robot-a")).is_null(); }, 10), 0) << b->Log();
  EXPECT_EQ(kept["version"], on_a["version"]);
  EXPECT_EQ(kept["bytes"], on_a["bytes"]);
}

TEST(Exchange, ThreeDaemonsAllSeeEachOtherAndEveryModel) {
  const int kDomain = 105;
  TempDir dir;
  const std::vector<std::string> ids = {"robot-a", "robot-b", "robot-c"};
  std::vector<std::unique_ptr<Process>> procs;
  for (const auto& id : ids) procs.push_back(StartRmxd(dir, RobotConfig(id, kDomain, dir.File(id + ".db"))));
  const double t = WaitUntil([&] {
    for (const auto& me : ids) {
      CmdResult r = Ctl(kDomain, me, {"models"});
      if (r.rc != 0 || r.json.size() != ids.size()) return false;
    }
    return true;
  }, 15);
  std::printf("measured: 3 daemons hold all 3 models %.2f s after start\n", t);
  ASSERT_GE(t, 0) << procs[0]->Log();
}

}  // namespace
}  // namespace rmx::test
