#!/usr/bin/env bash
# Growth plots (PNG, gnuplot) from an rmx-bench --csv file: transfer throughput over model size and
# discovery time over team size, medians with min-max bars.  Usage: scripts/bench-plots.sh CSV OUTDIR
set -euo pipefail
csv=$1 out=$2
mkdir -p "$out"
size_mb() { case $1 in 64KB) echo 0.0625;; 1MB) echo 1;; 16MB) echo 16;; 64MB) echo 64;; 128MB) echo 128;; esac; }
: > "$out/transfer.dat"
for s in 64KB 1MB 16MB 64MB 128MB; do
  row() { awk -F, -v n="$1" '$2 ~ "^"n"( x[0-9]+)?$" {print $3, $4, $5; f=1} END {if (!f) print "? ? ?"}' "$csv"; }
  echo "$(size_mb $s) $(row "rmx $s") $(row "rmx chunked $s") $(row "ddsperf $s")" >> "$out/transfer.dat"
done
awk -F, '$1 == "discovery" && $2 ~ /^discovery / {split($2, w, " "); print w[2], $3, $4, $5}' "$csv" > "$out/discovery.dat"
awk -F, '$1 == "discovery" && $2 ~ /^SIGKILL/ {gsub(/[^0-9]/, "", $2); print $2, $3, $4, $5}' "$csv" > "$out/sigkill.dat"
cat > "$out/transfer.gp" <<GP
set terminal pngcairo size 700,420
set output '$out/transfer.png'
set datafile missing '?'
set logscale xy
set xlabel 'model / sample size (MB)'
set ylabel 'MB/s (median, min-max)'
set key outside right
plot '$out/transfer.dat' using 1:3:2:4 with yerrorlines title 'rmx whole (rmx/Model)', \
     '' using 1:6:5:7 with yerrorlines title 'rmx chunked', \
     '' using 1:9:8:10 with yerrorlines title 'ddsperf'
GP
cat > "$out/discovery.gp" <<GP
set terminal pngcairo size 600,400
set output '$out/discovery.png'
set xlabel 'daemons started at once'
set ylabel 'ms (median, min-max)'
set key top left
plot '$out/discovery.dat' using 1:3:2:4 with yerrorlines title 'all list all others', \
     '$out/sigkill.dat' using 1:3:2:4 with yerrorlines title 'SIGKILLed peer marked lost'
GP
gnuplot "$out/transfer.gp"
gnuplot "$out/discovery.gp"
echo "wrote $out/transfer.png $out/discovery.png"
