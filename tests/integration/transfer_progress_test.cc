// Progress of a large chunked transfer as operators see it: rmx-inject offers a 24 MB model to rmxd
// at 3 MB/s (per-peer budget), and `rmxctl transfers --json` shows it part-way (0 < held < total,
// state fetching, a rate) before it completes and `done` after; `watch --once` draws its progress
// line meanwhile; a paused sender shows as stalled, and after the receiver restarts the chunks it
// had stored count as held. Also: the clear error when no daemon answers. Domains 205, 206, 209 (none).
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>

#include "integration/harness.h"

namespace rmx::test {
namespace {

constexpr int kDomain = 205;
constexpr uint64_t kModelBytes = 24'000'000;
constexpr uint64_t kBudget = 3'000'000;  // bytes/s: about 8 s for the model

// The incoming row of bench-a/big@1 in `rmxctl transfers --json`, or null.
Json Row(const CmdResult& r) {
  if (r.rc != 0 || !r.json.is_object() || !r.json.contains("incoming")) return nullptr;
  for (const auto& t : r.json["incoming"])
    if (t.value("owner", "") == "bench-a" && t.value("learner", "") == "big" && t.value("version", 0) == 1) return t;
  return nullptr;
}

TEST(TransferProgress, TransfersShowsPartialProgressThenDone) {
  TempDir dir;
  auto b = StartRmxd(dir, {{"robot_id", "robot-b"}, {"domain", kDomain}, {"store", dir.File("b.db")},
                           {"merge", {{"policy", "off"}}}});
  Process sender({Bin("rmx-inject"), "--domain", std::to_string(kDomain), "--owner", "bench-a", "--learner", "big",
                  "--model-version", "1", "--payload-bytes", std::to_string(kModelBytes), "--chunked",
                  "--budget-bytes-per-s", std::to_string(kBudget), "--linger-ms", "4000", "--wait-for", "robot-b",
                  "--timeout-ms", ScaledMs(60000)},
                 dir.File("sender.log"));
  const auto t0 = std::chrono::steady_clock::now();

  // Part-way: some but not all bytes held.
  Json partial;
  ASSERT_GE(WaitUntil([&] {
              Json t = Row(Ctl(kDomain, "robot-b", {"transfers"}));
              if (t.is_null() || t.value("finished_ms", int64_t(0)) != 0) return false;
              const uint64_t held = t.value("bytes_held", uint64_t(0));
              if (held == 0 || held >= t.value("bytes_total", uint64_t(0))) return false;
              partial = t;
              return true;
            }, 60), 0)
      << "no partial progress seen\n" << sender.Log() << b->Log();
  EXPECT_EQ(partial["state"], "fetching");
  EXPECT_GT(partial["bytes_total"].get<uint64_t>(), kModelBytes * 9 / 10);  // "about" that many bytes
  EXPECT_GT(partial["chunks_total"].get<uint64_t>(), 1u);
  EXPECT_LT(partial["chunks_held"].get<uint64_t>(), partial["chunks_total"].get<uint64_t>());
  EXPECT_GT(partial["fraction"].get<double>(), 0.0);
  EXPECT_LT(partial["fraction"].get<double>(), 1.0);
  EXPECT_EQ(partial["bytes_reused"], 0u);  // nothing of it was stored before
  EXPECT_GT(partial["started_ms"].get<int64_t>(), 0);

  // The human views while it is in flight: the table and watch's progress line.
  CmdResult table = RunCommand({Bin("rmxctl"), "--domain", std::to_string(kDomain), "--robot", "robot-b", "transfers"}, 15);
  CmdResult watch =
      RunCommand({Bin("rmxctl"), "--domain", std::to_string(kDomain), "--robot", "robot-b", "watch", "--once"}, 15);
  const double seen_at = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(table.rc, 0) << table.err;
  ASSERT_EQ(watch.rc, 0) << watch.err;
  EXPECT_NE(table.out.find("bench-a/big@1"), std::string::npos) << table.out;
  EXPECT_NE(watch.out.find("TRANSFERS ("), std::string::npos) << watch.out;
  EXPECT_NE(watch.out.find("bench-a/big@1 ["), std::string::npos) << watch.out;
  std::printf("part-way at %.1f s: %llu of %llu bytes, %llu of %llu chunks, %.2f MB/s\n%s\n%s", seen_at,
              (unsigned long long)partial["bytes_held"].get<uint64_t>(),
              (unsigned long long)partial["bytes_total"].get<uint64_t>(),
              (unsigned long long)partial["chunks_held"].get<uint64_t>(),
              (unsigned long long)partial["chunks_total"].get<uint64_t>(), partial["bytes_per_s"].get<double>() / 1e6,
              table.out.c_str(), watch.out.c_str());

  // Completed: done, everything held, kept in the list afterwards.
  Json done;
  ASSERT_GE(WaitUntil([&] {
              Json t = Row(Ctl(kDomain, "robot-b", {"transfers"}));
              if (t.is_null() || t.value("state", "") != "done") return false;
              done = t;
              return true;
            }, 60), 0)
      << Ctl(kDomain, "robot-b", {"transfers"}).out << sender.Log() << b->Log();
  EXPECT_EQ(done["bytes_held"], done["bytes_total"]);
  EXPECT_EQ(done["chunks_held"], done["chunks_total"]);
  EXPECT_GT(done["finished_ms"].get<int64_t>(), done["started_ms"].get<int64_t>());
  const double seconds = double(done["finished_ms"].get<int64_t>() - done["started_ms"].get<int64_t>()) / 1000.0;
  const double rate = done["bytes_per_s"].get<double>();
  std::printf("done: %llu bytes in %.2f s, %.2f MB/s on average (budget %.1f MB/s)\n",
              (unsigned long long)done["bytes_total"].get<uint64_t>(), seconds, rate / 1e6, double(kBudget) / 1e6);
  EXPECT_GT(rate, 0.0);
  EXPECT_LT(rate, 2.0 * double(kBudget));  // paced: at most the budget plus its one-second burst
  // The same through stats, which watch reads.
  CmdResult stats = Ctl(kDomain, "robot-b", {"stats"});
  ASSERT_EQ(stats.rc, 0) << stats.err;
  ASSERT_TRUE(stats.json.contains("transfers")) << stats.out;
  EXPECT_EQ(stats.json["transfers"]["in_flight"], 0);
  // The chunks stay for the next version: every byte of the payload, none pruned (7 days).
  EXPECT_EQ(stats.json["transfers"]["chunk_store"]["bytes"], done["bytes_total"]) << stats.out;
  EXPECT_EQ(stats.json["transfers"]["chunk_store"]["retention_s"], 7 * 24 * 3600);
  CmdResult listed = RunCommand({Bin("rmxctl"), "--domain", std::to_string(kDomain), "--robot", "robot-b", "transfers"}, 15);
  EXPECT_NE(listed.out.find("CHUNK STORE\n  " + std::to_string(done["chunks_total"].get<uint64_t>()) + " chunk(s)"),
            std::string::npos)
      << listed.out;
  // And the model is stored.
  CmdResult models = Ctl(kDomain, "robot-b", {"models", "--peer", "bench-a"});
  ASSERT_EQ(models.rc, 0) << models.err;
  ASSERT_TRUE(models.json.is_array() && models.json.size() == 1) << models.out;
  EXPECT_EQ(models.json[0]["version"], 1);
  sender.Signal(SIGKILL);
  sender.Wait(10);
}

// The sender pauses (SIGSTOP): the transfer shows as stalled. The receiving daemon is then killed
// and started again on the same store; the sender resumes: the new transfer starts with the chunks
// stored before the kill counted as held (bytes_reused), and completes. Domain 206.
TEST(TransferProgress, StalledThenResumedAfterARestartWithStoredChunksHeld) {
  constexpr int kStallDomain = 206;
  TempDir dir;
  const Json config = {{"robot_id", "robot-b"}, {"domain", kStallDomain}, {"store", dir.File("b.db")},
                       {"merge", {{"policy", "off"}}}};
  auto b = StartRmxd(dir, config);
  Process sender({Bin("rmx-inject"), "--domain", std::to_string(kStallDomain), "--owner", "bench-a", "--learner", "big",
                  "--model-version", "1", "--payload-bytes", std::to_string(kModelBytes), "--chunked",
                  "--budget-bytes-per-s", std::to_string(kBudget), "--linger-ms", ScaledMs(60000), "--wait-for", "robot-b",
                  "--timeout-ms", ScaledMs(90000)},
                 dir.File("sender.log"));
  auto transfers = [&] { return Row(Ctl(kStallDomain, "robot-b", {"transfers"})); };
  ASSERT_GE(WaitUntil([&] {
              Json t = transfers();
              return !t.is_null() && t.value("bytes_held", uint64_t(0)) >= kModelBytes / 4;
            }, 60), 0)
      << sender.Log() << b->Log();
  sender.Signal(SIGSTOP);
  const auto paused = std::chrono::steady_clock::now();
  Json stalled;
  ASSERT_GE(WaitUntil([&] {
              stalled = transfers();
              return !stalled.is_null() && stalled.value("state", "") == "stalled";
            }, 30), 0)
      << transfers().dump() << b->Log();
  const double stall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - paused).count();
  EXPECT_GT(stalled["bytes_held"].get<uint64_t>(), 0u);
  EXPECT_LT(stalled["bytes_held"].get<uint64_t>(), stalled["bytes_total"].get<uint64_t>());
  EXPECT_TRUE(stalled["eta_s"].is_null()) << stalled.dump();  // nothing in the rate window: unknown

  // The receiver restarts on the same store while the sender is paused.
  b->Signal(SIGKILL);
  b->Wait(10);
  b = StartRmxd(dir, config);
  sender.Signal(SIGCONT);
  Json done;
  ASSERT_GE(WaitUntil([&] {
              done = transfers();
              return !done.is_null() && done.value("state", "") == "done";
            }, 60), 0)
      << transfers().dump() << sender.Log() << b->Log();
  std::printf("stalled %.1f s after the sender paused, at %llu of %llu bytes; after the restart %llu bytes were "
              "already held, done in %.1f s\n",
              stall_s, (unsigned long long)stalled["bytes_held"].get<uint64_t>(),
              (unsigned long long)stalled["bytes_total"].get<uint64_t>(),
              (unsigned long long)done["bytes_reused"].get<uint64_t>(),
              double(done["finished_ms"].get<int64_t>() - done["started_ms"].get<int64_t>()) / 1000.0);
  EXPECT_GE(done["bytes_reused"].get<uint64_t>(), stalled["bytes_held"].get<uint64_t>());  // all stored ones
  EXPECT_LT(done["bytes_reused"].get<uint64_t>(), done["bytes_total"].get<uint64_t>());
  EXPECT_EQ(done["bytes_held"], done["bytes_total"]);
}

TEST(TransferProgress, NoDaemonIsAClearError) {
  CmdResult r = RunCommand({Bin("rmxctl"), "--domain", "209", "--timeout", "1", "transfers"}, 20);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("no rmxd answered 'transfers'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rmx::test
