// The store's damage checks and the sample limit against real rmxd processes (issue 22, repros 1, 5, 6).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "integration/harness.h"

namespace rmx::test {
namespace {

uint64_t Counter(int domain, const std::string& robot, const std::string& name) {
  CmdResult s = Ctl(domain, robot, {"stats"});
  if (s.rc != 0) return 0;
  return s.json["counters"].value(name, uint64_t(0));
}

std::string Rows(const TempDir& dir) {
  const std::string csv = dir.File("rows.csv");
  std::ofstream out(csv);
  out << "r,g,b,label\n";
  for (int i = 0; i < 30; i++) out << 0.01 * i << ",0.5,0.5," << (i % 2 ? "red" : "blue") << "\n";
  return csv;
}

// Repro 5: two daemons (different robot ids) ran on one store and both wrote into it.
// Repro 1: after `rm` of the store rmxd kept acknowledging ingests that a restart then lost.
TEST(StoreFault, ASecondRmxdIsRefusedAndADeletedStoreRefusesTheNextIngestAndSaysSo) {
  const int kDomain = 141;
  TempDir dir;
  Json cfg = RobotConfig("robot-b", kDomain, dir.File("b.db"));
  cfg.erase("sources");
  auto b = StartRmxd(dir, cfg);
  // StartRmxd does not wait: robot-b holds its store once it answers.
  ASSERT_GE(WaitUntil([&] { return Ctl(kDomain, "robot-b", {"stats"}).rc == 0; }, 10), 0) << b->Log();
  CmdResult second = RunCommand({Bin("rmxd"), "--config", dir.File("robot-b.json"), "--robot-id", "robot-c"}, 20);
  EXPECT_EQ(second.rc, 1) << second.err;
  EXPECT_NE(second.err.find("is open in another process"), std::string::npos) << second.err;
  const std::string csv = Rows(dir);
  ASSERT_EQ(Ctl(kDomain, "robot-b", {"ingest", "color", csv}).rc, 0);
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(dir.File(std::string("b.db") + suffix));
  CmdResult after = Ctl(kDomain, "robot-b", {"ingest", "color", csv});
  EXPECT_EQ(after.rc, 1) << after.out;
  EXPECT_NE(after.err.find("store damaged"), std::string::npos) << after.err;
  CmdResult stats = Ctl(kDomain, "robot-b", {"stats"});
  ASSERT_EQ(stats.rc, 0) << stats.err;
  EXPECT_NE(stats.json.value("store_damage", "").find("was deleted"), std::string::npos) << stats.out;
  EXPECT_GE(WaitUntil([&] { return Counter(kDomain, "robot-b", "store_damaged") == 1; }, 5), 0) << b->Log();
  EXPECT_NE(b->Log().find("is damaged"), std::string::npos) << b->Log();
}

// Repro 6: nothing bounded a model sent whole.
TEST(StoreFault, AModelSentWholeAboveTheSampleLimitIsDroppedAsTooLargeAndASmallOneTaken) {
  const int kDomain = 142;
  TempDir dir;
  Json cfg = RobotConfig("robot-b", kDomain, dir.File("b.db"));
  cfg.erase("sources");
  cfg["limits"] = {{"model_sample_bytes", 65536}};
  cfg["transfer"] = {{"chunked_min_bytes", 65536}};
  auto b = StartRmxd(dir, cfg);
  auto inject = [&](const std::string& learner, const std::string& bytes) {  // "0": a small trained model
    return RunCommand({Bin("rmx-inject"), "--domain", std::to_string(kDomain), "--owner", "robot-a", "--learner",
                       learner, "--payload-bytes", bytes, "--wait-for", "robot-b", "--timeout-ms", ScaledMs(8000)},
                      20);
  };
  ASSERT_EQ(inject("big", "200000").rc, 0);
  EXPECT_GE(WaitUntil([&] { return Counter(kDomain, "robot-b", "models_dropped/too_large") >= 1; }, 5), 0) << b->Log();
  ASSERT_EQ(inject("small", "0").rc, 0);
  EXPECT_GE(WaitUntil([&] { return Counter(kDomain, "robot-b", "models_received") >= 1; }, 5), 0) << b->Log();
  CmdResult models = Ctl(kDomain, "robot-b", {"models", "--peer", "robot-a"});
  ASSERT_EQ(models.rc, 0) << models.err;
  ASSERT_EQ(models.json.size(), 1u) << models.out;
  EXPECT_EQ(models.json[0]["learner"], "small");
  EXPECT_EQ(Counter(kDomain, "robot-b", "models_dropped/too_large"), 1u);
}

}  // namespace
}  // namespace rmx::test
