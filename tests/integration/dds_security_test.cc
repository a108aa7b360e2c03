// DDS Security (issue 8): daemons with the team's credentials (config/security/make-team.sh) exchange
// models; a participant without them matches none of their endpoints, so it neither reads nor injects
// a single sample; a robot whose permissions forbid publishing models receives models but cannot
// publish one. Domain 217.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "integration/harness.h"

namespace rmx::test {
namespace {

constexpr int kDomain = 217;

// rmxctl with a Cyclone config ("" = the built-in, unsecured loopback).
CmdResult SecCtl(const std::string& dds_config, const std::string& robot, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {Bin("rmxctl"), "--domain", std::to_string(kDomain), "--timeout",
                                   std::to_string(5 * TimeScale()), "--json"};
  if (!dds_config.empty()) argv.insert(argv.end(), {"--dds-config", dds_config});
  if (!robot.empty()) argv.insert(argv.end(), {"--robot", robot});
  argv.insert(argv.end(), args.begin(), args.end());
  return RunCommand(argv, 20);
}

uint64_t Counter(const CmdResult& stats, const std::string& name) {
  if (stats.rc != 0 || !stats.json.contains("counters")) return 0;
  return stats.json["counters"].value(name, uint64_t(0));
}

bool HoldsFrom(const std::string& cfg, const std::string& robot, const std::string& owner) {
  CmdResult r = SecCtl(cfg, robot, {"models", "--peer", owner});
  return r.rc == 0 && r.json.is_array() && !r.json.empty();
}

TEST(DdsSecurity, TeamExchangesOutsiderMatchesNothingSubscribeOnlyCannotPublish) {
  TempDir dir;
  const std::string team = dir.File("team");
  CmdResult made = RunCommand({"/bin/bash", SourcePath("config/security/make-team.sh"), team, "robot-a", "robot-b",
                               "--subscribe-only", "robot-s"}, 60);
  ASSERT_EQ(made.rc, 0) << made.out << made.err;
  auto secured = [&](const std::string& id, const std::string& profile) {
    Json c = RobotConfig(id, kDomain, dir.File(id + ".db"), profile);
    c["security"] = {{"team_dir", team}, {"dds", true}, {"require_signatures", true}};
    return c;
  };
  const std::string cfg_a = team + "/robot-a/cyclonedds.xml", cfg_b = team + "/robot-b/cyclonedds.xml",
                    cfg_s = team + "/robot-s/cyclonedds.xml";
  auto a = StartRmxd(dir, secured("robot-a", "rgb-camera"));
  auto b = StartRmxd(dir, secured("robot-b", "rgb-camera"));
  auto s = StartRmxd(dir, secured("robot-s", "rgb-camera"));
  // The outsider: the same software on the same domain, without the team's credentials.
  auto x = StartRmxd(dir, RobotConfig("robot-x", kDomain, dir.File("robot-x.db")));

  // Secured daemons find each other and exchange (signed) models.
  ASSERT_GE(WaitUntil([&] { return HoldsFrom(cfg_b, "robot-b", "robot-a") && HoldsFrom(cfg_a, "robot-a", "robot-b") &&
                                   HoldsFrom(cfg_s, "robot-s", "robot-a"); }, 60), 0)
      << a->Log() << b->Log() << s->Log();
  // The subscribe-only robot trained a model too, but may not publish it: nobody gets it.
  ASSERT_GE(WaitUntil([&] { return Counter(SecCtl(cfg_s, "robot-s", {"stats"}), "publish_forbidden") >= 1; }, 30), 0)
      << s->Log();
  // An rmx-inject with robot-s's credentials cannot even create a model writer.
  CmdResult inject_s = RunCommand({Bin("rmx-inject"), "--domain", std::to_string(kDomain), "--owner", "robot-s",
                                   "--dds-config", cfg_s, "--team-dir", team, "--timeout-ms", ScaledMs(3000)}, 30);
  EXPECT_NE(inject_s.rc, 0) << inject_s.out;
  // A second outsider publishes a model of its own.
  CmdResult inject_x = RunCommand({Bin("rmx-inject"), "--domain", std::to_string(kDomain), "--owner", "robot-q",
                                   "--timeout-ms", ScaledMs(2000)}, 30);
  ASSERT_TRUE(x->Running()) << x->Log();
  // Give the outsider's samples every chance to arrive.
  ASSERT_GE(WaitUntil([&] { return Counter(SecCtl("", "robot-x", {"stats"}), "models_published") >= 1; }, 30), 0)
      << x->Log();
  std::this_thread::sleep_for(std::chrono::seconds(3));

  for (const auto& [robot, cfg] : std::vector<std::pair<std::string, std::string>>{
           {"robot-a", cfg_a}, {"robot-b", cfg_b}, {"robot-s", cfg_s}}) {
    CmdResult peers = SecCtl(cfg, robot, {"peers"});
    ASSERT_EQ(peers.rc, 0) << peers.err;
    for (const auto& p : peers.json) {
      EXPECT_NE(p.value("robot_id", ""), "robot-x") << robot << " sees the outsider: " << peers.out;
      EXPECT_NE(p.value("robot_id", ""), "robot-q") << robot << ": " << peers.out;
    }
    EXPECT_FALSE(HoldsFrom(cfg, robot, "robot-x")) << robot;
    EXPECT_FALSE(HoldsFrom(cfg, robot, "robot-q")) << robot;
    if (robot != "robot-s") {
      EXPECT_FALSE(HoldsFrom(cfg, robot, "robot-s")) << robot << " holds the subscribe-only robot's model";
    }
    CmdResult st = SecCtl(cfg, robot, {"stats"});
    EXPECT_EQ(Counter(st, "models_dropped"), 0u) << robot << ": nothing reached intake: " << st.out;
    std::printf("measured: %s received %llu models, %llu announces, dropped %llu\n", robot.c_str(),
                (unsigned long long)Counter(st, "models_received"), (unsigned long long)Counter(st, "announces_received"),
                (unsigned long long)Counter(st, "models_dropped"));
  }
  // The outsider read nothing: no announce, no model, no membership of the team.
  CmdResult xs = SecCtl("", "robot-x", {"stats"});
  ASSERT_EQ(xs.rc, 0) << xs.err;
  EXPECT_EQ(Counter(xs, "announces_received"), 0u) << xs.out;
  // (It does get robot-q's model: that one came from another participant without credentials.)
  for (const char* owner : {"robot-a", "robot-b", "robot-s"}) EXPECT_FALSE(HoldsFrom("", "robot-x", owner)) << owner;
  EXPECT_EQ(Counter(xs, "memberships_received"), 0u) << xs.out;
  CmdResult xp = SecCtl("", "robot-x", {"peers"});
  ASSERT_EQ(xp.rc, 0);
  EXPECT_TRUE(xp.json.empty()) << xp.out;
  // An rmxctl without credentials gets no answer from a secured daemon.
  CmdResult plain = SecCtl("", "robot-a", {"stats"});
  EXPECT_NE(plain.rc, 0) << plain.out;
  std::printf("measured: outsider announces_received=%llu models_received=%llu; outsider's inject rc=%d; "
              "subscribe-only inject rc=%d\n",
              (unsigned long long)Counter(xs, "announces_received"), (unsigned long long)Counter(xs, "models_received"),
              inject_x.rc, inject_s.rc);
}

}  // namespace
}  // namespace rmx::test
