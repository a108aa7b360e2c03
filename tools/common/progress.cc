#include "common/progress.h"

#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace rmx::tools {

std::string Bar(double fraction, int width) {
  if (!(fraction > 0)) fraction = 0;  // also NaN
  if (fraction > 1) fraction = 1;
  const int full = int(std::floor(fraction * width));
  return "[" + std::string(size_t(full), '#') + std::string(size_t(width - full), '-') + "]";
}

std::string Megabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MB", bytes / 1e6);
  return buf;
}

std::string TransferLine(const TransferProgress& t, int bar_width) {
  const double f = t.total ? double(t.held) / double(t.total) : 1.0;
  char pct[16], held[24], rate[24];
  std::snprintf(pct, sizeof pct, "%5.1f%%", 100 * std::min(1.0, f));
  std::snprintf(held, sizeof held, "%.1f/%.1f MB", double(t.held) / 1e6, double(t.total) / 1e6);
  std::snprintf(rate, sizeof rate, "%.1f MB/s", t.bytes_per_s / 1e6);
  std::string line = t.name + " " + Bar(f, bar_width) + " " + pct + "  " + held + "  " + rate + "  ETA " +
                     (t.eta_s < 0 ? std::string("?") : Progress::Duration(t.eta_s));
  if (!t.state.empty()) line += "  " + t.state;
  return line;
}

Progress::Progress(std::string unit, int total, Options options)
    : unit_(std::move(unit)), total_(total > 0 ? total : 1), options_(std::move(options)) {
  tty_ = options_.json ? false : options_.tty >= 0 ? options_.tty == 1 : isatty(fileno(options_.out)) == 1;
  start_ = Now();
}

Progress::~Progress() {
  if (open_line_) std::fputc('\n', options_.out);
}

double Progress::Now() const {
  if (options_.now) return options_.now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string Progress::Duration(double s) {
  if (s < 0) s = 0;
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  } else if (s < 3600) {
    const long t = std::lround(s);
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  } else {
    const long m = std::lround(s / 60);
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", m / 60, m % 60);
  }
  return buf;
}

double Progress::SecondsLeft(int k, double elapsed_s) const {
  if (k <= 1) return -1;
  const double per_step = elapsed_s / double(k - 1);
  return per_step * double(total_ - k + 1);
}

std::string Progress::Line(int k, const std::string& detail, double elapsed_s) const {
  std::string line = unit_ + " " + std::to_string(k) + "/" + std::to_string(total_) + " | " + Duration(elapsed_s) + " elapsed | ";
  const double left = SecondsLeft(k, elapsed_s);
  line += left < 0 ? "time left unknown" : "~" + Duration(left) + " left";
  if (!detail.empty()) line += " | " + detail;
  return line;
}

void Progress::Print(const std::string& line) {
  if (!tty_ || !open_line_) {
    std::fprintf(options_.out, "%s\n", line.c_str());
    std::fflush(options_.out);
    return;
  }
  std::fprintf(options_.out, "\r%s\x1b[K\n", line.c_str());
  open_line_ = false;
  Step(last_, last_detail_);
}

void Progress::Around(const std::function<void()>& write) {
  if (!tty_ || !open_line_) {
    write();
    return;
  }
  std::fprintf(options_.out, "\r\x1b[K");  // back to the start of the line, erased
  std::fflush(options_.out);
  open_line_ = false;
  write();
  Step(last_, last_detail_);
}

void Progress::Step(int k, const std::string& detail) {
  last_ = k;
  last_detail_ = detail;
  const double elapsed = Now() - start_;
  if (options_.json) {
    const double left = SecondsLeft(k, elapsed);
    nlohmann::json j = {{"unit", unit_}, {"k", k}, {"n", total_}, {"elapsed_s", elapsed}, {"detail", detail}};
    j["left_s"] = left < 0 ? nlohmann::json(nullptr) : nlohmann::json(left);
    std::fprintf(options_.out, "%s\n", j.dump().c_str());
  } else if (tty_) {
    // Carriage return, the line, then erase to its end: redrawn in place.
    std::fprintf(options_.out, "\r%s\x1b[K", Line(k, detail, elapsed).c_str());
    open_line_ = true;
  } else {
    std::fprintf(options_.out, "%s\n", Line(k, detail, elapsed).c_str());
  }
  std::fflush(options_.out);
}

void Progress::Finish() {
  const double elapsed = Now() - start_;
  if (options_.json) {
    nlohmann::json j = {{"unit", unit_}, {"k", total_}, {"n", total_}, {"elapsed_s", elapsed}, {"left_s", 0.0}, {"done", true}};
    std::fprintf(options_.out, "%s\n", j.dump().c_str());
  } else {
    std::fprintf(options_.out, "%s%d %s%s done in %s%s\n", tty_ ? "\r" : "", total_, unit_.c_str(), total_ == 1 ? "" : "s",
                 Duration(elapsed).c_str(), tty_ ? "\x1b[K" : "");
  }
  open_line_ = false;
  std::fflush(options_.out);
}

}  // namespace rmx::tools
