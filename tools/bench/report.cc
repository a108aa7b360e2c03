#include <algorithm>
#include <cstdio>
#include <fstream>

#include "bench/bench.h"

namespace rmx::bench {

Summary Summarize(std::vector<double> v) {
  Summary s;
  s.n = int(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}

void Report(const BenchOptions& o, const std::string& section, const std::string& name, const Summary& s,
            const std::string& unit) {
  auto print = [&] {
    std::printf("  %-44s %12.4g %12.4g %12.4g  %-14s (n=%d)\n", name.c_str(), s.min, s.median, s.max, unit.c_str(), s.n);
    std::fflush(stdout);
  };
  if (o.progress) o.progress->Around(print);
  else print();
  if (o.csv.empty()) return;
  std::ofstream out(o.csv, std::ios::app);
  out << section << ',' << name << ',' << s.min << ',' << s.median << ',' << s.max << ',' << unit << ',' << s.n << '\n';
}

void Note(const std::string& line) {
  std::printf("%s\n  %-44s %12s %12s %12s\n", line.c_str(), "", "min", "median", "max");
  std::fflush(stdout);
}

}  // namespace rmx::bench
