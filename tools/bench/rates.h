// Throughput of a burst of equal-sized models from the times they were committed on the receiver.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace rmx::bench {

// The sustained rate of a burst, in bytes per millisecond: what was committed after the first
// `warmup` fraction of the models had been, divided by the time from that commit to the last one.
// It leaves out the burst's start-up (first writes into fresh memory, the receiver's first batch) as
// ddsperf's own figure leaves out the seconds before its first report. Commits come in batches with
// millisecond stamps: nullopt when the models after the warm-up were all committed in the same
// millisecond as it ended (too few batches to tell a rate).
inline std::optional<double> SustainedBytesPerMs(std::vector<double> committed_ms, double bytes_each,
                                                 double warmup = 0.2) {
  if (committed_ms.size() < 2 || !(bytes_each > 0) || !(warmup >= 0 && warmup < 1)) return std::nullopt;
  std::sort(committed_ms.begin(), committed_ms.end());
  const size_t k = std::min(committed_ms.size() - 1, size_t(std::floor(warmup * double(committed_ms.size()))));
  const double from = committed_ms[k];
  const double to = committed_ms.back();
  if (!(to > from)) return std::nullopt;
  // Only the models of later batches: those committed at `from` belong to the warm-up's last batch.
  const auto later = std::upper_bound(committed_ms.begin(), committed_ms.end(), from);
  return double(committed_ms.end() - later) * bytes_each / (to - from);
}

}  // namespace rmx::bench
