#!/usr/bin/env bash
# Barostat overhead (issue 18 §0): the per-step cost of a compress stage (nph tri, fix nph/sphere
# semantics) against `jampack nve` on the same jammed state, both through the fast kernel.
#
#   bash compare/bench/bench_compress.sh [BUILD_DIR] [WORK_DIR]   (defaults: build, /tmp/jampack_bench_compress)
#   REPS=7 THREADS=1 STEPS=2000 bash compare/bench/bench_compress.sh
#
# State: cases/packings/jam_N4000_mus0.3.data.gz (LAMMPS-jammed, P = 1e-5) held for 20000 steps by
# nph tri at P = 1e-5 (so it carries its springs), cases/small/jam_mus0.3_N1000.toml's scene. Per
# step = (t(STEPS steps) - t(1 step)) / (STEPS - 1) of the whole command (reading, setup and
# writing cancel), run and nve alternating; medians over REPS. nve at constant volume lets the
# frictional packing creep (its pressure relaxes and it loses ~3 % of its contacts in 2000 steps),
# so its steps get slightly cheaper than the held packing's: the ratio is a lower bound.
#
# Peer (when `lmp` is on the PATH; LAMMPS=0 skips it): the same ratio in LAMMPS, the exported deck
# of the same held state run as fix nph/sphere tri (the deck's compress stage) and with that fix
# replaced by fix nve/sphere, STEPS steps each on 1 MPI rank (THREADS=1) or THREADS ranks,
# alternating, per step = LAMMPS's own "Loop time" / STEPS; medians over REPS. It tells how much
# of jampack's barostat overhead any engine of fix nh's design pays (x -> lamda -> x remaps,
# temp/sphere + virial every step, neighbour lists checked against the moving box).
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/jampack_bench_compress}
reps=${REPS:-5}
threads=${THREADS:-1}
steps=${STEPS:-2000}
src=$(cd "$(dirname "$0")/../.." && pwd)
jp=$(cd "$build" && pwd)/jampack
mkdir -p "$work"
cd "$work"
scene() { sed -n '/^\[interaction\]/,/^seed/p' "$src/cases/small/jam_mus0.3_N1000.toml"; }
stage() {
  printf '[initial]\nfile = "%s"\n[[stage]]\nkind = "compress"\nbarostat = "nose_hoover"\ncouple = "tri"\n' "$1"
  printf 'pressure = 1e-05\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\nke_tol = 1e-30\np_tol = 1e-30\nmax_steps = %s\n' "$2"
  printf '[output]\nthermo_every = 1000000\ncheckpoint_every_minutes = 0\n'
}
{ scene; stage "$src/cases/packings/jam_N4000_mus0.3.data.gz" 20000; } > hold.toml
{ scene; stage hold/final.h5 "$steps"; } > steps.toml
{ scene; stage hold/final.h5 1; } > one.toml
[ -f hold/final.h5 ] || "$jp" run hold.toml -o hold --threads 2 --no-check > /dev/null
echo "# $(date -u +%F) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), threads $threads, $steps steps"
. "$src/compare/bench/timing.sh"  # seconds, median
run_cmd="$jp run steps.toml -o r --threads $threads --no-check"
nve_cmd="$jp nve hold/final.h5 --case steps.toml --steps $steps --threads $threads --no-check -o n.h5"
runs=() nves=()
for r in $(seq "$reps"); do
  rm -rf r r1
  a=$(seconds $run_cmd); b=$(seconds "$jp" run one.toml -o r1 --threads "$threads" --no-check)
  c=$(seconds $nve_cmd); d=$(seconds "$jp" nve hold/final.h5 --case one.toml --steps 1 --threads "$threads" --no-check -o n1.h5)
  runs+=("$(echo "1000 * ($a - $b) / ($steps - 1)" | bc -l)")
  nves+=("$(echo "1000 * ($c - $d) / ($steps - 1)" | bc -l)")
  printf 'rep %d: run %.4f ms/step, nve %.4f ms/step\n' "$r" "${runs[-1]}" "${nves[-1]}"
done
mr=$(median "${runs[@]}"); mn=$(median "${nves[@]}")
contacts=$(grep -o 'Z = [0-9.]*' r/run.log | head -1)
printf 'median: compress %.4f ms/step (%.3g particle-steps/s), nve %.4f ms/step (%.3g); compress / nve speed = %.1f %%  [%s]\n' \
  "$mr" "$(echo "4000 / $mr * 1000" | bc -l)" "$mn" "$(echo "4000 / $mn * 1000" | bc -l)" "$(echo "100 * $mn / $mr" | bc -l)" "final $contacts"
echo "commands (in $work): $run_cmd ; $nve_cmd"

command -v lmp > /dev/null && [ "${LAMMPS:-1}" != 0 ] || exit 0
rm -rf lmp_nph lmp_nve
"$jp" export lammps steps.toml lmp_nph > /dev/null
mkdir -p lmp_nve
cp lmp_nph/initial.data lmp_nve/
sed 's|^fix  *jp_baro all nph/sphere .*|fix             jp_baro all nve/sphere|' lmp_nph/in.lammps > lmp_nve/in.lammps
grep -q 'jp_baro all nve/sphere' lmp_nve/in.lammps || { echo "bench_compress: no nph/sphere fix in the exported deck" >&2; exit 1; }
loop_ms() {  # deck folder -> ms per step from LAMMPS's "Loop time of T on P procs for S steps"
  (cd "$1" && mpirun --allow-run-as-root --oversubscribe -np "$threads" lmp -in in.lammps -log log.lammps -screen none)
  awk '/^Loop time of/ { t = $4; s = $9 } END { printf "%.6f", 1000 * t / s }' "$1/log.lammps"
}
lnph=() lnve=()
for r in $(seq "$reps"); do
  lnph+=("$(loop_ms lmp_nph)"); lnve+=("$(loop_ms lmp_nve)")
  printf 'LAMMPS rep %d: nph/sphere %.4f ms/step, nve/sphere %.4f ms/step\n' "$r" "${lnph[-1]}" "${lnve[-1]}"
done
ma=$(median "${lnph[@]}"); mb=$(median "${lnve[@]}")
printf 'LAMMPS median (%s ranks): nph/sphere %.4f ms/step, nve/sphere %.4f ms/step; nph / nve speed = %.1f %%\n' \
  "$threads" "$ma" "$mb" "$(echo "100 * $mb / $ma" | bc -l)"
echo "LAMMPS decks: $work/lmp_nph/in.lammps, $work/lmp_nve/in.lammps (lmp -in in.lammps, $steps steps)"
