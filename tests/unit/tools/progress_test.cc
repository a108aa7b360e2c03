#include "common/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace rmx::tools {
namespace {

// Everything a Progress printed to a memory stream, with a clock the test moves.
struct Capture {
  char* buf = nullptr;
  size_t size = 0;
  std::FILE* f = open_memstream(&buf, &size);
  double t = 100.0;
  ~Capture() {
    if (f) std::fclose(f);  // found by LeakSanitizer: the stream itself was never closed
    std::free(buf);
  }
  std::string Text() { std::fflush(f); return std::string(buf, size); }
  Progress::Options Opts(int tty, bool json = false) {
    Progress::Options o;
    o.out = f;
    o.tty = tty;
    o.json = json;
    o.now = [this] { return t; };
    return o;
  }
};

TEST(Progress, DurationsReadLikeAClock) {
  EXPECT_EQ(Progress::Duration(4.24), "4.2s");
  EXPECT_EQ(Progress::Duration(62), "1m02s");
  EXPECT_EQ(Progress::Duration(3599.6), "60m00s");
  EXPECT_EQ(Progress::Duration(7500), "2h05m");
  EXPECT_EQ(Progress::Duration(-3), "0.0s");
}

TEST(Progress, TimeLeftIsTheMeanStepTimesTheStepsNotDone) {
  Capture c;
  Progress p("seed", 10, c.Opts(0));
  EXPECT_LT(p.SecondsLeft(1, 0), 0);   // nothing done yet: unknown
  // 2 steps done in 60 s: 30 s per step, steps 3..10 (8 of them) left.
  EXPECT_DOUBLE_EQ(p.SecondsLeft(3, 60), 240);
  EXPECT_EQ(p.Line(3, "HSV/RGB", 60), "seed 3/10 | 1m00s elapsed | ~4m00s left | HSV/RGB");
  EXPECT_EQ(p.Line(1, "", 0), "seed 1/10 | 0.0s elapsed | time left unknown");
}

TEST(Progress, PlainOutputIsOneLinePerStep) {
  Capture c;
  {
    Progress p("seed", 2, c.Opts(0));
    p.Next();
    c.t += 5;
    p.Next("last");
    c.t += 5;
    p.Finish();
  }
  EXPECT_EQ(c.Text(), "seed 1/2 | 0.0s elapsed | time left unknown\n"
                      "seed 2/2 | 5.0s elapsed | ~5.0s left | last\n"
                      "2 seeds done in 10.0s\n");
}

TEST(Progress, OnATerminalTheLineIsRedrawnInPlace) {
  Capture c;
  {
    Progress p("case", 3, c.Opts(1));
    p.Step(1);
    c.t += 2;
    p.Step(2);
  }  // destroyed with the line open: it ends it
  EXPECT_EQ(c.Text(), "\rcase 1/3 | 0.0s elapsed | time left unknown\x1b[K"
                      "\rcase 2/3 | 2.0s elapsed | ~4.0s left\x1b[K\n");
}

TEST(Progress, OutputOfTheToolGoesAboveTheProgressLine) {
  Capture c;
  {
    Progress p("seed", 2, c.Opts(1));
    p.Step(1);
    p.Print("seed 1: accuracy 0.91");
  }
  EXPECT_EQ(c.Text(), "\rseed 1/2 | 0.0s elapsed | time left unknown\x1b[K"
                      "\rseed 1: accuracy 0.91\x1b[K\n"
                      "\rseed 1/2 | 0.0s elapsed | time left unknown\x1b[K\n");
  Capture plain;
  Progress q("seed", 2, plain.Opts(0));
  q.Step(1);
  q.Print("result");
  EXPECT_EQ(plain.Text(), "seed 1/2 | 0.0s elapsed | time left unknown\nresult\n");
}

TEST(Progress, OutputOnAnotherStreamGetsTheLineOutOfItsWay) {
  Capture c;
  std::string order;  // what reached the terminal, in order: the progress stream, then the report
  {
    Progress p("case", 2, c.Opts(1));
    p.Step(1);
    p.Around([&] { order = c.Text(); });  // the report is written here (stdout in rmx-bench)
  }
  // The line was erased before the report and drawn again after it.
  EXPECT_EQ(order, "\rcase 1/2 | 0.0s elapsed | time left unknown\x1b[K\r\x1b[K");
  EXPECT_EQ(c.Text(), order + "\rcase 1/2 | 0.0s elapsed | time left unknown\x1b[K\n");
  Capture plain;
  Progress q("case", 2, plain.Opts(0));
  q.Step(1);
  bool ran = false;
  q.Around([&] { ran = true; });
  EXPECT_TRUE(ran);
  EXPECT_EQ(plain.Text(), "case 1/2 | 0.0s elapsed | time left unknown\n");  // nothing to take away
}

TEST(Progress, JsonIsOneObjectPerLine) {
  Capture c;
  Progress p("seed", 4, c.Opts(1, true));  // json wins over a terminal
  p.Step(1, "a");
  c.t += 10;
  p.Step(2, "b");
  p.Finish();
  std::istringstream lines(c.Text());
  std::string l;
  std::vector<nlohmann::json> docs;
  while (std::getline(lines, l)) docs.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(docs.size(), 3u);
  EXPECT_TRUE(docs[0]["left_s"].is_null());
  EXPECT_EQ(docs[1]["k"], 2);
  EXPECT_EQ(docs[1]["n"], 4);
  EXPECT_DOUBLE_EQ(docs[1]["elapsed_s"].get<double>(), 10);
  EXPECT_DOUBLE_EQ(docs[1]["left_s"].get<double>(), 30);
  EXPECT_EQ(docs[1]["detail"], "b");
  EXPECT_EQ(docs[2]["done"], true);
}

TEST(TransferLine, BarPercentRateAndTimeLeft) {
  EXPECT_EQ(Bar(0.5, 10), "[#####-----]");
  EXPECT_EQ(Bar(-1, 4), "[----]");
  EXPECT_EQ(Bar(2, 4), "[####]");
  EXPECT_EQ(Megabytes(64e6), "64.0 MB");
  TransferProgress t{"robot-a/big@1", 16'000'000, 64'000'000, 8e6, 6.0, "fetching"};
  EXPECT_EQ(TransferLine(t, 8), "robot-a/big@1 [##------]  25.0%  16.0/64.0 MB  8.0 MB/s  ETA 6.0s  fetching");
  t.eta_s = -1, t.bytes_per_s = 0, t.state = "stalled";
  EXPECT_EQ(TransferLine(t, 8), "robot-a/big@1 [##------]  25.0%  16.0/64.0 MB  0.0 MB/s  ETA ?  stalled");
  t.total = 0, t.held = 0, t.state = "";  // nothing to fetch counts as complete
  EXPECT_EQ(TransferLine(t, 4), "robot-a/big@1 [####] 100.0%  0.0/0.0 MB  0.0 MB/s  ETA ?");
}

}  // namespace
}  // namespace rmx::tools
