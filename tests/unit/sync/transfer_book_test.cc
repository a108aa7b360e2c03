// TransferBook on a hand-driven clock: partial progress and its rate/ETA, stall detection, chunks
// found in the store counting as held (but not as rate), verifying, completion, failure, and how long
// finished transfers are kept.
#include "sync/transfer_book.h"

#include <gtest/gtest.h>

namespace rmx::sync {
namespace {

constexpr int64_t kWallBase = 1'700'000'000'000;

struct Fixture {
  int64_t now = 0;
  TransferBook book;
  explicit Fixture(TransferBook::Options o = {})
      : book([&] {
          o.now_ms = [this] { return now; };
          o.wall_ms = [this] { return kWallBase + now; };
          return o;
        }()) {}
};

TransferRow Only(const TransferBook& b) {
  auto rows = b.Snapshot();
  EXPECT_EQ(rows.size(), 1u);
  return rows.empty() ? TransferRow() : rows[0];
}

TEST(TransferBook, PartialProgressHasRateAndTimeLeft) {
  Fixture f;
  f.book.Begin("robot-a", "big", "property", 3, 10'000'000, 40, 0, 0);
  TransferRow r = Only(f.book);
  EXPECT_EQ(r.state, "fetching");
  EXPECT_EQ(r.bytes_held, 0u);
  EXPECT_EQ(r.eta_s, -1);  // no progress yet: unknown
  EXPECT_EQ(r.started_ms, kWallBase);
  // 1 MB per second for 3 s.
  for (int s = 1; s <= 3; s++) {
    f.now = s * 1000;
    f.book.Held("robot-a", "big", 3, uint64_t(s) * 1'000'000, uint64_t(s) * 4);
  }
  r = Only(f.book);
  EXPECT_EQ(r.state, "fetching");
  EXPECT_EQ(r.bytes_held, 3'000'000u);
  EXPECT_EQ(r.chunks_held, 12u);
  EXPECT_NEAR(r.Fraction(), 0.3, 1e-12);
  EXPECT_NEAR(r.bytes_per_s, 1e6, 1);
  EXPECT_NEAR(r.eta_s, 7.0, 1e-6);
  EXPECT_EQ(r.last_progress_ms, kWallBase + 3000);
  EXPECT_EQ(r.finished_ms, 0);
}

TEST(TransferBook, RateIsOverTheRecentWindowOnly) {
  TransferBook::Options o;
  o.window_ms = 2000;
  o.stall_ms = 60000;
  Fixture f(o);
  f.book.Begin("robot-a", "big", "property", 1, 100'000'000, 100, 0, 0);
  // Fast at first (10 MB/s for 2 s), then 1 MB/s for 4 s: the window sees only the slow part.
  f.now = 1000, f.book.Held("robot-a", "big", 1, 10'000'000, 10);
  f.now = 2000, f.book.Held("robot-a", "big", 1, 20'000'000, 20);
  for (int s = 3; s <= 6; s++) f.now = s * 1000, f.book.Held("robot-a", "big", 1, 20'000'000 + uint64_t(s - 2) * 1'000'000, 20 + s);
  TransferRow r = Only(f.book);
  EXPECT_NEAR(r.bytes_per_s, 1e6, 1);
  EXPECT_NEAR(r.eta_s, (100e6 - 24e6) / 1e6, 1e-6);
  // A second later with nothing new: the window (5 s .. 7 s) holds 1 MB in 2 s.
  f.now = 7000;
  EXPECT_NEAR(Only(f.book).bytes_per_s, 0.5e6, 1);
}

TEST(TransferBook, NoChunkForStallTimeIsStalledAndRecovers) {
  TransferBook::Options o;
  o.stall_ms = 5000;
  o.window_ms = 5000;
  Fixture f(o);
  f.book.Begin("robot-a", "big", "property", 1, 8'000'000, 8, 0, 0);
  f.now = 1000, f.book.Held("robot-a", "big", 1, 1'000'000, 1);
  f.now = 6000;
  EXPECT_EQ(Only(f.book).state, "fetching");  // exactly the stall time: not yet
  f.now = 6001;
  TransferRow r = Only(f.book);
  EXPECT_EQ(r.state, "stalled");
  EXPECT_EQ(r.last_progress_ms, kWallBase + 1000);
  f.now = 12000;
  r = Only(f.book);
  EXPECT_EQ(r.bytes_per_s, 0);  // nothing in the window
  EXPECT_EQ(r.eta_s, -1);
  // The same amount again (a repeated report) is no progress.
  f.book.Held("robot-a", "big", 1, 1'000'000, 1);
  EXPECT_EQ(Only(f.book).state, "stalled");
  f.now = 12500, f.book.Held("robot-a", "big", 1, 2'000'000, 2);
  r = Only(f.book);
  EXPECT_EQ(r.state, "fetching");
  EXPECT_GT(r.bytes_per_s, 0);
}

TEST(TransferBook, ChunksFoundInTheStoreCountAsHeldNotAsRate) {
  Fixture f;
  // A resumed transfer: 6 of 10 MB (24 of 40 chunks) already stored.
  f.book.Begin("robot-a", "big", "property", 2, 10'000'000, 40, 6'000'000, 24);
  TransferRow r = Only(f.book);
  EXPECT_EQ(r.bytes_held, 6'000'000u);
  EXPECT_EQ(r.bytes_reused, 6'000'000u);
  EXPECT_EQ(r.chunks_held, 24u);
  EXPECT_NEAR(r.Fraction(), 0.6, 1e-12);
  EXPECT_EQ(r.bytes_per_s, 0);
  f.now = 2000, f.book.Held("robot-a", "big", 2, 7'000'000, 28);
  r = Only(f.book);
  EXPECT_NEAR(r.bytes_per_s, 0.5e6, 1);  // 1 MB fetched in 2 s; the 6 MB found are not a rate
  EXPECT_NEAR(r.eta_s, 6.0, 1e-6);
  f.now = 4000, f.book.Held("robot-a", "big", 2, 10'000'000, 40);
  f.book.Done("robot-a", "big", 2);
  r = Only(f.book);
  EXPECT_EQ(r.state, "done");
  EXPECT_NEAR(r.bytes_per_s, 1e6, 1);  // 4 MB fetched in 4 s
}

TEST(TransferBook, VerifyingThenDone) {
  Fixture f;
  f.book.Begin("robot-a", "big", "property", 1, 4'000'000, 4, 0, 0);
  f.now = 2000, f.book.Held("robot-a", "big", 1, 4'000'000, 4);
  f.book.Verifying("robot-a", "big", 1);
  TransferRow r = Only(f.book);
  EXPECT_EQ(r.state, "verifying");
  EXPECT_EQ(r.eta_s, 0);
  f.now = 60000;
  EXPECT_EQ(Only(f.book).state, "verifying");  // verifying is never "stalled"
  EXPECT_EQ(f.book.InFlight(), 1u);
  f.book.Done("robot-a", "big", 1);
  EXPECT_EQ(f.book.InFlight(), 0u);
  r = Only(f.book);
  EXPECT_EQ(r.state, "done");
  EXPECT_EQ(r.finished_ms, kWallBase + 60000);
  EXPECT_EQ(r.eta_s, 0);
  EXPECT_EQ(r.bytes_held, r.bytes_total);
}

TEST(TransferBook, FailuresKeepTheirReason) {
  Fixture f;
  f.book.Begin("robot-a", "big", "property", 1, 4'000'000, 4, 0, 0);
  f.now = 1000, f.book.Held("robot-a", "big", 1, 1'000'000, 1);
  f.book.Failed("robot-a", "big", 1, "superseded by version 2");
  f.book.Failed("robot-c", "huge", 7, "malformed manifest");  // never begun
  auto rows = f.book.Snapshot();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].owner, "robot-c");  // newest finished first
  EXPECT_EQ(rows[0].state, "failed");
  EXPECT_EQ(rows[0].reason, "malformed manifest");
  EXPECT_EQ(rows[1].state, "failed");
  EXPECT_EQ(rows[1].reason, "superseded by version 2");
  EXPECT_EQ(rows[1].bytes_held, 1'000'000u);  // how far it got
  EXPECT_EQ(rows[1].eta_s, -1);
  // Reports for a transfer that is no longer in flight change nothing.
  f.book.Held("robot-a", "big", 1, 2'000'000, 2);
  f.book.Done("robot-a", "big", 1);
  EXPECT_EQ(f.book.Snapshot()[1].state, "failed");
}

TEST(TransferBook, TheSameVersionAnnouncedAfreshReplacesTheOldEntry) {
  Fixture f;
  f.book.Begin("robot-a", "big", "property", 1, 4'000'000, 4, 0, 0);
  f.now = 1000;
  f.book.Begin("robot-a", "big", "property", 1, 5'000'000, 5, 1'000'000, 1);
  auto rows = f.book.Snapshot();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].state, "fetching");
  EXPECT_EQ(rows[0].bytes_total, 5'000'000u);
  EXPECT_EQ(rows[1].state, "failed");
}

TEST(TransferBook, InFlightFirstThenFinishedNewestFirstKeptForAWhile) {
  TransferBook::Options o;
  o.keep_finished = 2;
  o.keep_finished_ms = 10000;
  Fixture f(o);
  for (uint64_t v = 1; v <= 3; v++) {
    f.now = int64_t(v) * 100;
    f.book.Begin("robot-a", "m" + std::to_string(v), "property", v, 100, 1, 0, 0);
    f.book.Held("robot-a", "m" + std::to_string(v), v, 100, 1);
    f.book.Done("robot-a", "m" + std::to_string(v), v);
  }
  f.now = 400;
  f.book.Begin("robot-b", "late", "property", 1, 100, 1, 0, 0);
  f.now = 500;
  f.book.Begin("robot-b", "later", "property", 1, 100, 1, 0, 0);
  auto rows = f.book.Snapshot();
  ASSERT_EQ(rows.size(), 4u);  // two in flight, the newest two of three finished
  EXPECT_EQ(rows[0].learner, "late");
  EXPECT_EQ(rows[1].learner, "later");
  EXPECT_EQ(rows[2].learner, "m3");
  EXPECT_EQ(rows[3].learner, "m2");
  f.now = 300 + 10001;  // m3 finished at 300: older than keep_finished_ms now
  rows = f.book.Snapshot();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].learner, "later");
}

}  // namespace
}  // namespace rmx::sync
