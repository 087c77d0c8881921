#!/usr/bin/env bash
# Fault injection: `kill -9` at random moments of `jampack nve` runs that overwrite an existing
# output, and checks that the output is always either the previous file (byte for byte) or a
# complete new one (byte for byte the output of an uninterrupted run), never half-written.
#
#   bash tools/fault_injection.sh [BUILD_DIR] [TRIALS] [WORK_DIR] [FROM]
#
# The kill comes at a uniform random moment in [FROM d, 1.1 d], d the uninterrupted run's wall
# time; FROM = 0 (default) covers the whole run, FROM = 0.7 concentrates the kills on the final
# write and rename.
#
# Prints one line per outcome class and exits non-zero if any output was neither. Results go in
# RELIABILITY.md ("Fault injection").
set -euo pipefail
build=${1:-build}
trials=${2:-100}
work=${3:-/tmp/jampack_fault_injection}
from=${4:-0}
root=$(cd "$(dirname "$0")/.." && pwd)
jampack=$(cd "$build" && pwd)/jampack
input=$root/cases/packings/jam_N4000_mus0.3.data.gz
case_file=$root/cases/jam_mus0.3.toml
rm -rf "$work" && mkdir -p "$work"
cd "$work"
run() { "$jampack" nve "$input" --case "$case_file" --steps "$1" --threads 1 --no-check -o "$2" > /dev/null; }
# The two files an interrupted run may leave: the previous output (10 steps) and the new one (20).
# (Both written under the name out.h5: the command line is part of the file's provenance.)
run 10 out.h5 && mv out.h5 old.h5
start=$(date +%s.%N); run 20 out.h5; end=$(date +%s.%N)
mv out.h5 new.h5
duration=$(echo "$end - $start" | bc -l)
echo "uninterrupted run: ${duration} s; killing at uniform random moments in [${from} d, 1.1 d]"
old=0; new=0; bad=0; tmp_left=0
for ((t = 1; t <= trials; t++)); do
  cp old.h5 out.h5
  rm -f out.h5.tmp
  delay=$(awk -v d="$duration" -v f="$from" -v s="$RANDOM" 'BEGIN { srand(s); printf "%.4f", (f + (1.1 - f) * rand()) * d }')
  # jampack itself in the background (not a shell function: $! must be the process killed)
  "$jampack" nve "$input" --case "$case_file" --steps 20 --threads 1 --no-check -o out.h5 > /dev/null 2>&1 & pid=$!
  sleep "$delay"
  kill -9 "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  ! kill -0 "$pid" 2> /dev/null || { echo "trial $t: process $pid still alive"; exit 1; }
  if cmp -s out.h5 old.h5; then old=$((old + 1))
  elif cmp -s out.h5 new.h5; then new=$((new + 1))
  else bad=$((bad + 1)); cp out.h5 "bad_$t.h5"; echo "trial $t (kill after $delay s): output is neither"; fi
  [ -e out.h5.tmp ] && tmp_left=$((tmp_left + 1))
done
echo "trials $trials: previous file intact $old, complete new file $new, neither $bad; a .tmp left by the killed process in $tmp_left (kill -9 cannot be cleaned up; the next write replaces it)"
[ "$bad" -eq 0 ]
