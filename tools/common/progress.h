// A progress display for long runs of n steps (the seeds of a reproduction, the cases of a benchmark):
// "seed 3/10 | 1m02s elapsed | ~2m05s left | condition HSV/RGB". On a terminal the line is redrawn in
// place (ANSI); otherwise, and with `json`, one line per step ({"unit","k","n","elapsed_s","left_s",
// "detail"} as JSON). It writes to stderr by default, so that a tool's stdout stays its report.
// Not thread-safe.
#pragma once

#include <cstdio>
#include <functional>
#include <string>

namespace rmx::tools {

// One transfer of `total` bytes, as a line for people:
// "robot-a/big@1 [#########-----------]  45.2%  28.9/64.0 MB  8.0 MB/s  ETA 4.4s  fetching".
struct TransferProgress {
  std::string name;
  uint64_t held = 0, total = 0;
  double bytes_per_s = 0;
  double eta_s = -1;   // < 0: unknown
  std::string state;   // fetching, stalled, verifying, ...
};
std::string TransferLine(const TransferProgress& t, int bar_width = 24);
// "[#####-----]" with `width` cells between the brackets; fraction clamped to 0..1.
std::string Bar(double fraction, int width);
// Decimal megabytes with one decimal: "64.0 MB".
std::string Megabytes(double bytes);

class Progress {
 public:
  struct Options {
    std::FILE* out = stderr;
    bool json = false;                  // one JSON object per line
    int tty = -1;                       // -1: ask isatty(out); 0: plain lines; 1: redraw in place
    std::function<double()> now;        // seconds on a monotonic clock; empty = steady_clock
  };

  // `unit` names a step ("seed"); `total` > 0 steps are expected.
  Progress(std::string unit, int total, Options options);
  Progress(std::string unit, int total) : Progress(std::move(unit), total, Options()) {}
  ~Progress();  // ends a line left open in place
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Step k (1-based) begins. Time left is estimated from the steps done so far (k-1), so the first
  // step shows none.
  void Step(int k, const std::string& detail = "");
  // The step after the last one shown (the first when none was).
  void Next(const std::string& detail = "") { Step(last_ + 1, detail); }
  // Prints one line of the tool's own output (a result, a warning) above the progress line, which
  // is then redrawn; a plain line otherwise.
  void Print(const std::string& line);
  // Runs `write`, which prints to another stream that shares the terminal (a report on stdout), with
  // the progress line taken off the screen first and drawn again after; just runs it otherwise.
  void Around(const std::function<void()>& write);
  // All steps are done: prints the total time.
  void Finish();

  // The text of the line Step(k, detail) prints at `elapsed_s` (without ANSI), for tests and logs.
  std::string Line(int k, const std::string& detail, double elapsed_s) const;
  // -1 when unknown (k <= 1).
  double SecondsLeft(int k, double elapsed_s) const;
  // "4.2s", "1m02s", "2h05m"
  static std::string Duration(double seconds);

 private:
  double Now() const;
  std::string unit_;
  int total_;
  Options options_;
  bool tty_;
  bool open_line_ = false;
  int last_ = 0;
  std::string last_detail_;
  double start_;
};

}  // namespace rmx::tools
