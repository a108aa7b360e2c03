#!/usr/bin/env bash
# Runs libFuzzer targets one after another (one core) and prints, per target, executions, new corpus
# inputs and crashes. Usage: tests/fuzz/run.sh <bin dir> <seconds per target> <target>...
# Inputs the fuzzer finds go to <bin dir>/../fuzz-work/<target>/; crashes to .../crashes/<target>/.
# The repo corpus (tests/fuzz/corpus/<target>/) is read, not written: merge finds into it with
#   fuzz-<target> -merge=1 tests/fuzz/corpus/<target> <work dir>
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$1; seconds=$2; shift 2
work=$(cd "$bin/.." && pwd)/fuzz-work
status=0
printf '%-24s %12s %10s %8s %8s\n' target executions exec/s corpus crashes
for t in "$@"; do
  mkdir -p "$work/$t" "$work/crashes/$t"
  log="$work/$t.log"
  "$bin/fuzz-$t" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=2048 -timeout=20 \
    -artifact_prefix="$work/crashes/$t/" "$work/$t" "$here/corpus/$t" >"$log" 2>&1
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  crashes=$(find "$work/crashes/$t" -type f | wc -l)
  corpus=$(find "$work/$t" -type f | wc -l)
  printf '%-24s %12s %10s %8s %8s\n' "$t" "${execs:-?}" "${rate:-?}" "$corpus" "$crashes"
  [ "$crashes" -eq 0 ] || status=1
done
exit $status
