#!/usr/bin/env bash
# S(q) benchmark: end-to-end `jampack sq` on H5MD inputs, median of REPEATS runs, with the time
# split (read / sort / spread / FFT / rest) and peak memory that jampack prints.
#
#   bash compare/bench/bench_sq.sh [BUILD_DIR] [WORK_DIR]        (defaults: build, /tmp/jampack_bench)
#   SIZES="1e6 1e7" REPEATS=3 BIG=1 bash compare/bench/bench_sq.sh   (BIG=1 adds N = 8e7, ~12 GB)
#
# Prints one line per configuration with the exact command that produced it.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/jampack_bench}
repeats=${REPEATS:-3}
sizes=${SIZES:-"1e6 1e7"}
mkdir -p "$work"
jp="$build/jampack"
mk="$build/make_sq_input"
src=$(cd "$(dirname "$0")/../.." && pwd)

echo "# $(date -u +%F) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
for n in $sizes; do
  [ -f "$work/random_$n.h5" ] || "$mk" random "$n" "$work/random_$n.h5" >/dev/null
  # The LAMMPS-jammed N = 4000 packing replicated to N (1e6: 5x5x10, 1e7: 10x10x25).
  case $n in
    1e6) rep="5 5 10" ;;
    1e7) rep="10 10 25" ;;
    8e7) rep="20 20 50" ;;
    *) rep="" ;;
  esac
  if [ -n "$rep" ] && [ ! -f "$work/jammed_$n.h5" ]; then
    "$mk" replicate "$src/cases/packings/jam_N4000_mus0.3.data.gz" $rep "$work/jammed_$n.h5" >/dev/null
  fi
done
if [ "${BIG:-0}" = 1 ]; then
  [ -f "$work/jammed_8e7.h5" ] || "$mk" replicate "$src/cases/packings/jam_N4000_mus0.3.data.gz" 20 20 50 "$work/jammed_8e7.h5" >/dev/null
fi

run_case() {  # input qmax tol [extra args]
  local input=$1 qmax=$2 tol=$3
  shift 3
  local cmd="$jp sq $input --qmax $qmax --tol $tol $* -o $work/out.csv"
  local lines=()
  for ((r = 0; r < repeats; r++)); do
    lines+=("$($cmd 2>&1 | tr '\n' ' ' || true)")
  done
  # median by total time
  local med
  med=$(printf '%s\n' "${lines[@]}" | awk '{for(i=1;i<=NF;i++) if($i=="total"){t=$(i+1); gsub(/[^0-9.]/,"",t)}; print t "\t" $0}' |
    sort -g | awk -v k=$(((repeats + 1) / 2)) 'NR==k' | cut -f2-)
  echo "$med"
  echo "    command: $cmd"
}

for n in $sizes; do
  for kind in random jammed; do
    f="$work/${kind}_$n.h5"
    [ -f "$f" ] || continue
    for qmax in 1 2; do
      for tol in 1e-3 1e-6 1e-9; do
        run_case "$f" $qmax $tol
      done
    done
  done
done
# Folded full-range run to q sigma = 20 on the largest size.
last=$(echo $sizes | awk '{print $NF}')
run_case "$work/jammed_$last.h5" 20 1e-3 --fold 10
if [ "${BIG:-0}" = 1 ]; then
  run_case "$work/jammed_8e7.h5" 1 1e-6
fi
