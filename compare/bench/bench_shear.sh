#!/usr/bin/env bash
# The cost of a shear stage against plain velocity Verlet on the same packing (issue 34: shear at
# >= 90 % of `jampack nve`'s particle-steps/s), and LAMMPS on the exported deck as the peer:
#   nve          jampack nve (fix nve/sphere), STEPS steps
#   shear x      jampack run, one shear stage, plane xz, remap x (affine map every step), volume
#   shear v      the same with remap v (Lees-Edwards image velocities: the general-radius kernel)
#   shear p      remap x with normal = "pressure" (fix nph/sphere z beside fix deform)
#   lmp shear x  the exported deck of "shear x" in lmp (RANKS MPI ranks)
# each a median over REPS alternating runs of the whole command's wall time (the start, the read
# and the write are < 2 % of it at the default size), with --no-check.
#
#   bash compare/bench/bench_shear.sh [BUILD_DIR] [WORK_DIR]      (defaults: build, /tmp/jampack_bench_shear)
#   REPS=5 THREADS=1 RANKS=1 STEPS=20000 bash compare/bench/bench_shear.sh
#
# Packing: cases/packings/jam_N4000_mus0.3.data.gz (LAMMPS-jammed, phi 0.584), the scene of
# cases/jam_mus0.3.toml; rate 1e-4 (strain 0.06 over 20000 steps: a dense packing at work, no flip).
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/jampack_bench_shear}
reps=${REPS:-5}
threads=${THREADS:-1}
ranks=${RANKS:-1}
steps=${STEPS:-20000}
src=$(cd "$(dirname "$0")/../.." && pwd)
jp=$(cd "$build" && pwd)/jampack
mkdir -p "$work"
cd "$work"
zcat "$src/cases/packings/jam_N4000_mus0.3.data.gz" > start.data
n=$(awk '/atoms/ {print $1; exit}' start.data)
scene=$(sed -n '/^\[interaction\]/,/^dt/p' "$src/cases/jam_mus0.3.toml")
strain=$(awk -v s="$steps" 'BEGIN {printf "%.10g", 1e-4 * s * 0.03}')
shear_case() {  # remap extra-keys
  printf '%s\n\n[initial]\nfile = "start.data"\n\n[[stage]]\nkind = "shear"\nplane = "xz"\nrate = 1e-4\nstrain = %s\nremap = "%s"\n%s\n[output]\nthermo_every = %s\n' \
    "$scene" "$strain" "$1" "$2" "$steps"
}
printf '%s\n' "$scene" > scene.toml
shear_case x "" > shear_x.toml
shear_case v "" > shear_v.toml
shear_case x $'normal = "pressure"\npressure = 1e-5\npdamp = 12.0\nptemp = 0.06' > shear_p.toml
rm -rf lmp && "$jp" export lammps shear_x.toml lmp > /dev/null
. "$src/compare/bench/timing.sh"  # seconds, median
declare -A times
names=(nve shear_x shear_v shear_p lmp_shear_x)
for ((k = 0; k < reps; k++)); do
  times[nve]+=" $(seconds "$jp" nve start.data --case scene.toml --steps "$steps" -o nve.h5 --threads "$threads" --no-check)"
  for c in x v p; do
    rm -rf "run_$c"
    times[shear_$c]+=" $(seconds "$jp" run "shear_$c.toml" -o "run_$c" --threads "$threads" --no-check)"
  done
  if command -v lmp > /dev/null; then
    times[lmp_shear_x]+=" $(cd lmp && seconds mpirun --allow-run-as-root --oversubscribe -np "$ranks" lmp -in in.lammps -log log.lammps -screen none)"
  fi
done
echo "command: REPS=$reps THREADS=$threads RANKS=$ranks STEPS=$steps bash compare/bench/bench_shear.sh $build $work"
echo "machine: nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); N = $n, $steps steps"
nve_median=$(median ${times[nve]})
for name in "${names[@]}"; do
  [ -n "${times[$name]:-}" ] || continue
  m=$(median ${times[$name]})
  awk -v name="$name" -v m="$m" -v n="$n" -v s="$steps" -v nve="$nve_median" -v all="${times[$name]# }" \
    'BEGIN {printf "%-12s median %8.3f s  %6.2f M particle-steps/s  (%.0f %% of nve)  (%s)\n", name, m, n * s / m / 1e6, 100 * nve / m, all}' 
done
