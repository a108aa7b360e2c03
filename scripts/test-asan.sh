#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (CMake option RMX_ASAN), in its own
# build directory (default build/asan; set RMX_ASAN_BUILD_DIR to change it). Extra arguments go to
# ctest, e.g. `-L unit` or `-E PacketLoss`. rmxd and the tools are instrumented too: the integration
# harness fails a test when a process it started printed a sanitizer report.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
dir=${RMX_ASAN_BUILD_DIR:-build/asan}
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRMX_ASAN=ON -DRMX_WERROR=ON >/dev/null
cmake --build "$dir" -j"$(nproc)"
cd "$dir"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
ctest --output-on-failure -j"$(nproc)" --timeout 600 "$@"
