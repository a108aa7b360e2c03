#!/usr/bin/env bash
# rmxd's threads under ThreadSanitizer (CMake option RMX_TSAN), in build/tsan (set RMX_TSAN_BUILD_DIR to
# change it): the threaded unit tests (net, sync, daemon, store) and the multi-daemon integration tests
# (rmxd, rmxctl and the tools instrumented; the harness fails a test whose processes printed a TSan
# report). Races inside Debian's uninstrumented Cyclone DDS are suppressed (tests/sanitizers/tsan.supp
# says why). Not part of CI (docs/robustness.md has the last run).
# Usage: scripts/test-tsan.sh [gtest filter for the integration tests, default: all of them]
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
src=$(pwd)
dir=${RMX_TSAN_BUILD_DIR:-build/tsan}
filter=${1:-*}
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRMX_TSAN=ON -DRMX_WERROR=ON >/dev/null
cmake --build "$dir" -j"$(nproc)" --target unit_net unit_sync unit_daemon unit_store integration_tests
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=0 second_deadlock_stack=1 history_size=4 suppressions=$src/tests/sanitizers/tsan.supp}
cd "$dir"
status=0
for t in unit_net unit_sync unit_daemon unit_store; do
  echo "== $t"
  out=$(timeout 900 "./bin/$t" 2>&1) || status=1
  if grep -q "WARNING: ThreadSanitizer" <<<"$out"; then
    grep -A30 "WARNING: ThreadSanitizer" <<<"$out"
    status=1
  fi
  grep -E "^\[  (PASSED|FAILED) " <<<"$out" || true
done
echo "== integration_tests --gtest_filter=$filter"
timeout 3600 ./bin/integration_tests --gtest_filter="$filter" || status=1
exit $status
