// Chunked model transfer between real processes: rmx-inject offers a 64 MB property model as a
// manifest plus content-addressed chunks, rmxd fetches the chunks it lacks, verifies the reassembled
// envelope and stores it. A small change re-sends a small fraction; a killed sender's transfer resumes.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <sstream>

#include "integration/harness.h"

namespace rmx::test {
namespace {

constexpr size_t kModelBytes = 64 << 20;

Json Config(const std::string& id, int domain, const std::string& store) {
  return {{"robot_id", id}, {"domain", domain}, {"store", store}, {"merge", {{"policy", "off"}}}};
}

uint64_t Counter(int domain, const std::string& robot, const std::string& name) {
  CmdResult s = Ctl(domain, robot, {"stats"});
  if (s.rc != 0) return 0;
  return s.json["counters"].value(name, uint64_t(0));
}

uint64_t StoredVersion(int domain, const std::string& robot, const std::string& owner) {
  CmdResult m = Ctl(domain, robot, {"models", "--peer", owner});
  if (m.rc != 0 || !m.json.is_array()) return 0;
  for (const auto& row : m.json)
    if (row.value("learner", "") == "big") return row.value("version", uint64_t(0));
  return 0;
}

std::vector<std::string> InjectArgs(int domain, uint64_t version, int changed, uint64_t budget) {
  return {Bin("rmx-inject"), "--domain", std::to_string(domain), "--owner", "bench-a", "--learner", "big",
          "--model-version", std::to_string(version), "--payload-bytes", std::to_string(kModelBytes),
          "--changed-properties", std::to_string(changed), "--chunked", "--budget-bytes-per-s", std::to_string(budget),
          "--linger-ms", "4000", "--wait-for", "robot-b", "--timeout-ms", ScaledMs(120000), "--json", "1"};
}

// The last JSON line of rmx-inject's output.
Json LastJson(const std::string& out) {
  std::istringstream in(out);
  Json last;
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && l[0] == '{') last = Json::parse(l, nullptr, false);
  return last;
}

TEST(ChunkedTransfer, SmallChangeToA64MbModelResendsUnderTenPercent) {
  const int kDomain = 73;
  TempDir dir;
  auto b = StartRmxd(dir, Config("robot-b", kDomain, dir.File("b.db")));
  const auto t0 = std::chrono::steady_clock::now();
  CmdResult first = RunCommand(InjectArgs(kDomain, 1, 0, 0), 150);
  ASSERT_EQ(first.rc, 0) << first.err;
  ASSERT_GE(WaitUntil([&] { return StoredVersion(kDomain, "robot-b", "bench-a") == 1; }, 120), 0) << b->Log();
  const double first_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Json j1 = LastJson(first.out);
  ASSERT_TRUE(j1.is_object()) << first.out;

  const auto t1 = std::chrono::steady_clock::now();
  CmdResult second = RunCommand(InjectArgs(kDomain, 2, 1, 0), 150);
  ASSERT_EQ(second.rc, 0) << second.err;
  ASSERT_GE(WaitUntil([&] { return StoredVersion(kDomain, "robot-b", "bench-a") == 2; }, 120), 0) << b->Log();
  const double second_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  const Json j2 = LastJson(second.out);
  ASSERT_TRUE(j2.is_object()) << second.out;
  const double model = j2["bytes"].get<double>();
  const double resent = j2["bytes_served"].get<double>();
  std::printf("first transfer: %.0f of %.0f bytes in %.2f s; after a small change: %.0f bytes (%.2f %%) in %.2f s\n",
              j1["bytes_served"].get<double>(), model, first_s, resent, 100 * resent / model, second_s);
  EXPECT_GT(j1["bytes_served"].get<double>(), 0.9 * model);
  EXPECT_GT(resent, 0);
  EXPECT_LT(resent, 0.10 * model);
  EXPECT_EQ(Counter(kDomain, "robot-b", "models_dropped"), 0u);
}

TEST(ChunkedTransfer, TransferInterruptedBySigkillResumes) {
  const int kDomain = 74;
  TempDir dir;
  auto b = StartRmxd(dir, Config("robot-b", kDomain, dir.File("b.db")));
  // 8 MB/s: the 64 MB transfer takes about 8 s, long enough to kill the sender in the middle.
  {
    Process sender(InjectArgs(kDomain, 1, 0, 8000000), dir.File("sender1.log"));
    ASSERT_GE(WaitUntil([&] { return Counter(kDomain, "robot-b", "chunk_bytes_received") >= kModelBytes / 4; }, 90), 0)
        << sender.Log() << b->Log();
    sender.Signal(SIGKILL);
    sender.Wait(10);
  }
  const uint64_t before = Counter(kDomain, "robot-b", "chunk_bytes_received");
  ASSERT_LT(before, kModelBytes) << "the transfer finished before the sender was killed";
  EXPECT_EQ(StoredVersion(kDomain, "robot-b", "bench-a"), 0u);
  CmdResult again = RunCommand(InjectArgs(kDomain, 1, 0, 0), 150);
  ASSERT_EQ(again.rc, 0) << again.err;
  ASSERT_GE(WaitUntil([&] { return StoredVersion(kDomain, "robot-b", "bench-a") == 1; }, 120), 0) << b->Log();
  const Json j = LastJson(again.out);
  ASSERT_TRUE(j.is_object()) << again.out;
  const double model = j["bytes"].get<double>();
  const double resent = j["bytes_served"].get<double>();
  const uint64_t total = Counter(kDomain, "robot-b", "chunk_bytes_received");
  std::printf("killed after %llu bytes had arrived; the restarted sender sent %.0f of %.0f bytes; received in all %llu\n",
              (unsigned long long)before, resent, model, (unsigned long long)total);
  EXPECT_LT(resent, model - 0.9 * double(before));  // it did not start over
  EXPECT_LT(double(total), 1.1 * model);
}

}  // namespace
}  // namespace rmx::test
