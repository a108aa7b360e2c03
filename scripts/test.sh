#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds with warnings as errors, runs every unit and
# integration test (integration tests start real rmxd processes on loopback, one at a time).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh -DRMX_WERROR=ON -DRMX_DEBUG_INFO=lines
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 300
