#!/usr/bin/env bash
# The cost of the contact-kernel gate every `jampack run` and `jampack nve` pays (300 spheres of
# the scene, 1000 steps fast against reference at rest and 1000 under nph tri): the wall time of a
# short run with the gate minus the same run with --no-check, medians over REPS, alternating.
#
#   bash compare/bench/bench_gate.sh [BUILD_DIR] [WORK_DIR]     (defaults: build, /tmp/jampack_bench_gate)
#   REPS=7 THREADS=2 bash compare/bench/bench_gate.sh
#
# Case: cases/small/jam_mus0.3_N1000.toml (mu_s = 0.3, the paper's law) with its compress stage cut
# to 1000 steps; the gate's cost does not depend on the case's N.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/jampack_bench_gate}
reps=${REPS:-5}
threads=${THREADS:-2}
src=$(cd "$(dirname "$0")/../.." && pwd)
jp=$(cd "$build" && pwd)/jampack
mkdir -p "$work"
cd "$work"
sed -e 's/^max_steps = .*/max_steps = 1000/' -e '/^snapshots/d' "$src/cases/small/jam_mus0.3_N1000.toml" > case.toml
. "$src/compare/bench/timing.sh"  # seconds, median
with=(); without=()
for ((k = 0; k < reps; k++)); do
  rm -rf A B
  with+=("$(seconds "$jp" run case.toml -o A --threads "$threads")")
  without+=("$(seconds "$jp" run case.toml -o B --threads "$threads" --no-check)")
done
mw=$(median "${with[@]}"); mo=$(median "${without[@]}")
echo "command: REPS=$reps THREADS=$threads bash compare/bench/bench_gate.sh $build $work"
echo "machine: nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "run with the gate:    median $(printf '%.3f' "$mw") s  (${with[*]})"
echo "run with --no-check:  median $(printf '%.3f' "$mo") s  (${without[*]})"
echo "gate: $(echo "$mw - $mo" | bc -l | xargs printf '%.3f') s"
grep -o 'contact-kernel check .*' A/run.log | cut -c1-200
