#!/usr/bin/env bash
# Regenerates the seed inputs of tests/fuzz/corpus/ (files named seed-*; inputs the fuzzer found
# are kept beside them). Usage: tests/fuzz/seed.sh <build dir with fuzz-make-seeds>
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
"$build/bin/fuzz-make-seeds" tests/fuzz/corpus
mkdir -p tests/fuzz/corpus/config
for f in config/robots/*.json config/demo/*.json; do
  cp "$f" "tests/fuzz/corpus/config/seed-$(basename "$f" .json)"
done
