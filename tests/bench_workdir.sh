#!/usr/bin/env bash
# rmx-bench's default workdir (a fresh $TMPDIR/rmx-bench-PID) is removed when the bench ends, and kept
# with --keep: a left-behind workdir holds B's store, GBs after the large transfer sizes.
# Usage: bench_workdir.sh RMX_BENCH SCRATCH_DIR DOMAIN
set -euo pipefail
bench=$1 base=$2 domain=$3
rm -rf "$base"
mkdir -p "$base"
run() { TMPDIR=$base timeout 120 "$bench" --smoke --domain "$domain" "$@" latency; }

run > "$base/plain.txt"
used=$(sed -n 's/^rmx-bench: .*, workdir \([^,]*\), built for .*/\1/p' "$base/plain.txt")
if [[ $used != "$base"/rmx-bench-* ]]; then
  echo "FAIL: the default workdir '$used' is not in \$TMPDIR ($base)"; cat "$base/plain.txt"; exit 1
fi
if [[ -e $used ]]; then echo "FAIL: $used was left behind"; exit 1; fi

run --keep > "$base/keep.txt"
kept=$(sed -n 's/^rmx-bench: kept //p' "$base/keep.txt")
if [[ $kept != "$base"/rmx-bench-* || ! -d $kept ]]; then
  echo "FAIL: --keep did not keep the workdir ('$kept')"; cat "$base/keep.txt"; exit 1
fi
rm -rf "$base"
echo "ok: the default workdir is removed, and kept with --keep"
