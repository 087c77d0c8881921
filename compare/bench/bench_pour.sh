#!/usr/bin/env bash
# The pour stage against LAMMPS running its exported deck (issue 34 §3: pouring >= 2x LAMMPS,
# THREADS jampack threads against RANKS MPI ranks):
#   jampack   jampack run of a pour case capped at STEPS steps (batches inserted in their layers,
#             falling, landing: the whole protocol up to that step), --no-check
#   lmp       `jampack export lammps` of the same case in lmp (fix pour in the same layers, fix
#             wall/gran, fix gravity), capped at the same step
# each a median over REPS alternating runs of the whole command's wall time. Both insert the same
# batches by the same rule, so the particle counts along the two runs agree to the insertion steps:
# the particle-steps (summed from jampack's thermo.csv, n_inserted every 1000 steps) are jampack's,
# and the ratio of the wall times is the figure.
#
#   bash compare/bench/bench_pour.sh [BUILD_DIR] [WORK_DIR]     (defaults: build, /tmp/jampack_bench_pour)
#   REPS=3 THREADS=2 RANKS=2 STEPS=600000 CASE=cases/pour/pour_mus0.3_N2000.toml bash compare/bench/bench_pour.sh
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/jampack_bench_pour}
reps=${REPS:-3}
threads=${THREADS:-2}
ranks=${RANKS:-2}
steps=${STEPS:-600000}
src=$(cd "$(dirname "$0")/../.." && pwd)
case_file=${CASE:-$src/cases/pour/pour_mus0.3_N2000.toml}
jp=$(cd "$build" && pwd)/jampack
mkdir -p "$work"
cd "$work"
sed -e "s/^max_steps = .*/max_steps = $steps/" -e "s/^thermo_every = .*/thermo_every = 1000/" "$case_file" > pour.toml
rm -rf lmp && "$jp" export lammps pour.toml lmp > /dev/null
. "$src/compare/bench/timing.sh"  # seconds, median
jp_times="" lmp_times=""
for ((k = 0; k < reps; k++)); do
  rm -rf run
  jp_times+=" $(seconds "$jp" run pour.toml -o run --threads "$threads" --no-check)"
  if command -v lmp > /dev/null; then
    lmp_times+=" $(cd lmp && seconds mpirun --allow-run-as-root --oversubscribe -np "$ranks" lmp -in in.lammps -log log.lammps -screen none)"
  fi
done
# Particle-steps: the thermo rows every 1000 steps, each standing for the 1000 steps before it.
jp_ps=$(awk -F, '/^#/ {next} $1 == "stage" {for (i = 1; i <= NF; i++) if ($i == "n_inserted") c = i; next}
                 c && NR > 1 {s += 1000 * $c} END {print s + 0}' run/thermo.csv)
echo "command: REPS=$reps THREADS=$threads RANKS=$ranks STEPS=$steps CASE=$case_file bash compare/bench/bench_pour.sh $build $work"
echo "machine: nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $steps steps; jampack: $(tail -n 1 run/thermo.csv | awk -F, -v c=1 '{print "last row step " $2}'), $(grep -m1 'stage 1' run/run.log | cut -c1-80)"
m=$(median $jp_times)
awk -v m="$m" -v ps="$jp_ps" -v all="${jp_times# }" 'BEGIN {printf "jampack  median %8.3f s  %6.2f M particle-steps/s  (%s)\n", m, ps / m / 1e6, all}'
if [ -n "$lmp_times" ]; then
  if grep -q "^ERROR" lmp/log.lammps; then  # the deck stopped short: its time is not the protocol's
    echo "lmp      STOPPED EARLY at step $(grep -E '^ +[0-9]+ +[0-9]+ ' lmp/log.lammps | tail -n 1 | awk '{print $1}'): $(grep -m1 '^ERROR' lmp/log.lammps)"
    exit 1
  fi
  l=$(median $lmp_times)
  awk -v l="$l" -v m="$m" -v ps="$jp_ps" -v all="${lmp_times# }" \
    'BEGIN {printf "lmp      median %8.3f s  %6.2f M particle-steps/s  (%s); jampack is %.2fx faster\n", l, ps / l / 1e6, all, l / m}'
fi
