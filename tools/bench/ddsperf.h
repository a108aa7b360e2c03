// Cyclone's own ddsperf, run with the same configuration and domain as the rmx figures beside it.
#pragma once

#include <string>

#include "bench/bench.h"

namespace rmx::bench {

// Path of the Cyclone XML every process of the run uses (writes the built-in one when o.dds_config is "").
std::string CycloneConfigPath(const BenchOptions& o);

// `ddsperf sub` + `ddsperf pub size BYTES` for `seconds`: MB/s (10^6 bytes) received over the whole
// seconds the publisher was matched. kUnavailable when ddsperf is not installed.
Result<double> DdsperfThroughput(const BenchOptions& o, size_t bytes, int seconds);
// `ddsperf ping` + `ddsperf pong`: the median round trip in microseconds.
Result<double> DdsperfRoundTripMedianUs(const BenchOptions& o, int seconds);

}  // namespace rmx::bench
