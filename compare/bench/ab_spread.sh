#!/usr/bin/env bash
# Paired comparison of two bench_spread binaries on a noisy machine: runs A and B alternately
# PAIRS times on the same arguments and prints the medians of each and the median (and range) of
# the per-pair ratios B/A of one field of bench_spread's second output line:
#   FIELD=6 (default) the median spread time of the REPEATS, FIELD=15 the minimum, FIELD=4 the
#   median sort time.
#
#   bash compare/bench/ab_spread.sh OLD_BINARY NEW_BINARY PAIRS INPUT QMAX TOL UPSAMPLING THREADS REPEATS
#
# Copy the old binary away before rebuilding (cp build/bench_spread /tmp/bench_old). Speed is
# measured here, not asserted: the script only reports.
set -euo pipefail
if [ $# -ne 9 ]; then
  sed -n '2,10p' "$0" >&2
  exit 2
fi
A=$1; B=$2; P=$3; shift 3
for ((i = 0; i < P; i++)); do
  a=$("$A" "$@" | sed -n 2p | awk -v f="${FIELD:-6}" '{print $f}')
  b=$("$B" "$@" | sed -n 2p | awk -v f="${FIELD:-6}" '{print $f}')
  echo "$a $b"
done | /usr/bin/python3 -c "
import sys, statistics as st
p = [tuple(map(float, l.split())) for l in sys.stdin if l.strip()]
r = [b / a for a, b in p]
print('pairs %d  median A %.4f  median B %.4f  median ratio B/A %.3f  (ratios %.3f..%.3f)' % (
    len(p), st.median(a for a, b in p), st.median(b for a, b in p), st.median(r), min(r), max(r)))
"
