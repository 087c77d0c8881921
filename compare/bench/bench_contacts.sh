#!/usr/bin/env bash
# Contact-mechanics throughput: `jampack nve` against LAMMPS on the same packing, replication and
# step count, measured in the same run (issue 3, BENCHMARKS.md).
#
#   bash compare/bench/bench_contacts.sh [BUILD_DIR] [WORK_DIR]   (defaults: build, /tmp/jampack_bench_contacts)
#   REPS="2 4 6" REPEATS=3 bash compare/bench/bench_contacts.sh     (rep 2, 4, 6: N = 32k, 256k, 864k)
#   WORKERS="2" FEATURES="all0.3" ...                                 (only 2 threads / 2 ranks; one law)
#   STYLES="gran" ...          (LAMMPS styles for mu_s = 0 / 0.3: "granular gran" by default; all0.3
#                               always runs granular with rolling and twisting)
#
# Input: the LAMMPS-jammed packing cases/packings/jam_N4000_mus0.3.data.gz (phi = 0.584) replicated
# rep^3 times; 2000 steps of velocity Verlet (fix nve/sphere), dt 0.03, neighbour skin 0.3 for
# both codes. Feature sets: mu_s = 0 (cases/jam_mus0.toml), mu_s = 0.3 (cases/jam_mus0.3.toml),
# mu_s = mu_r = mu_t = 0.3 (cases/jam_all0.3.toml); LAMMPS styles granular and gran/hooke/history
# (compare/bench/in.bench_contacts; gran/hooke/history has no rolling or twisting).
# The engines of one feature set and size take turns within each repeat (jampack 1, 2 threads,
# LAMMPS 1, 2 ranks, then again), so that a slow spell of the machine falls on all of them.
# Each line: the median particle-steps/s over REPEATS runs, peak resident memory per particle
# (GNU time; for LAMMPS summed over its ranks, the largest of the repeats, with its own "Per MPI rank
# memory" estimate beside it), and the command.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/jampack_bench_contacts}
reps=${REPS:-"2 4"}
repeats=${REPEATS:-3}
workers=${WORKERS:-"1 2"}
features=${FEATURES:-"mus0 mus0.3 all0.3"}
styles=${STYLES:-"granular gran"}
src=$(cd "$(dirname "$0")/../.." && pwd)
jp=$(cd "$build" && pwd)/jampack
mk=$(cd "$build" && pwd)/make_sq_input
mkdir -p "$work"
cd "$work"
[ -f jam_N4000_mus0.3.data ] || zcat "$src/cases/packings/jam_N4000_mus0.3.data.gz" > jam_N4000_mus0.3.data
have_lmp=1
command -v lmp > /dev/null && command -v mpirun > /dev/null || have_lmp=0

echo "# $(date -u +%F) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); 2000 steps, skin 0.3"
echo "# feature    N        engine                       workers  Mparticle-steps/s (median of $repeats)  bytes/particle (peak RSS, all ranks)"

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

# Per engine configuration (key "engine workers"): the rates of the repeats, the largest peak RSS,
# particle count, LAMMPS's own memory estimate and the command.
declare -A rates rss natoms own command

jampack_run() {  # feature rep threads
  local feature=$1 rep=$2 threads=$3 key="jampack fast|$3" out mem
  local cmd="$jp nve jam_rep$rep.h5 --case $src/cases/jam_$feature.toml --steps 2000 --skin 0.3 --threads $threads --no-check -o out.h5"
  out=$( { /usr/bin/time -f 'maxrss_kb %M' $cmd; } 2>&1 )
  rates[$key]+=" $(echo "$out" | sed -n 's/.* = \([0-9.e+]*\) particle-steps\/s.*/\1/p')"
  mem=$(echo "$out" | sed -n 's/^maxrss_kb \([0-9]*\)/\1/p')
  [ "$mem" -gt "${rss[$key]:-0}" ] && rss[$key]=$mem
  natoms[$key]=$(echo "$out" | sed -n 's/.*N = \([0-9]*\),.*/\1/p')
  command[$key]="(cd $work && $cmd)"
}

lammps_run() {  # feature rep ranks style
  local feature=$1 rep=$2 ranks=$3 style=$4 key="LAMMPS $4|$3" mus=0.3
  [ "$feature" = mus0 ] && mus=0.0
  # Each rank runs under GNU time, so that the memory column is the sum of the ranks' peak RSS,
  # measured as jampack's is (LAMMPS's own "Per MPI rank memory" estimate counts only its big
  # arrays and is printed beside it).
  local cmd="mpirun --allow-run-as-root --oversubscribe -np $ranks /usr/bin/time -f maxrss_kb=%M lmp -in $src/compare/bench/in.bench_contacts -var data jam_N4000_mus0.3.data -var rep $rep -var style $style -var mus $mus -log log.bench -screen none"
  # (grep -o: the ranks' lines can arrive interleaved on one line; the largest run is kept)
  local run_rss loop t atoms
  run_rss=$($cmd 2>&1 > /dev/null | grep -o 'maxrss_kb=[0-9]*' | cut -d= -f2 | awk '{s += $1} END {print s + 0}')
  [ "$run_rss" -gt "${rss[$key]:-0}" ] && rss[$key]=$run_rss
  loop=$(grep -m1 '^Loop time' log.bench)
  t=$(echo "$loop" | awk '{print $4}')
  atoms=$(echo "$loop" | awk '{print $(NF-1)}')
  natoms[$key]=$atoms
  rates[$key]+=" $(awk -v n="$atoms" -v t="$t" 'BEGIN{print n*2000/t}')"
  own[$key]=$(grep -m1 'Per MPI rank memory' log.bench | awk -v p="$ranks" '{print $(NF-3)*p}')
  command[$key]="(cd $work && $cmd)"
}

report() {  # feature key
  local feature=$1 key=$2 med n memory
  med=$(printf '%s\n' ${rates[$key]} | median)
  n=${natoms[$key]}
  memory=$(awk -v m="${rss[$key]}" -v n="$n" 'BEGIN{printf "%.0f", m*1024/n}')
  [ -n "${own[$key]:-}" ] && memory="$memory $(awk -v o="${own[$key]}" -v n="$n" 'BEGIN{printf "(own estimate %.0f)", o*1048576/n}')"
  printf '%-12s %-8s %-28s %-8s %-40s %s\n' "$feature" "$n" "${key%|*}" "${key#*|}" \
    "$(awk -v r="$med" 'BEGIN{printf "%.2f", r/1e6}')" "$memory"
  echo "    runs (Mparticle-steps/s):$(printf ' %s' ${rates[$key]} | awk '{for (i = 1; i <= NF; i++) printf " %.2f", $i/1e6}')"
  echo "    command: ${command[$key]}"
}

for rep in $reps; do
  [ -f "jam_rep$rep.h5" ] || "$mk" replicate jam_N4000_mus0.3.data "$rep" "$rep" "$rep" "jam_rep$rep.h5" > /dev/null
  for feature in $features; do
    rates=() rss=() natoms=() own=() command=()
    for ((r = 0; r < repeats; r++)); do
      for threads in $workers; do jampack_run "$feature" "$rep" "$threads"; done
      if [ "$have_lmp" = 1 ]; then
        for ranks in $workers; do
          if [ "$feature" = all0.3 ]; then
            lammps_run "$feature" "$rep" "$ranks" granular_all
          else
            for style in $styles; do lammps_run "$feature" "$rep" "$ranks" "$style"; done
          fi
        done
      fi
    done
    for threads in $workers; do report "$feature" "jampack fast|$threads"; done
    if [ "$have_lmp" = 1 ]; then
      for ranks in $workers; do
        if [ "$feature" = all0.3 ]; then
          report "$feature" "LAMMPS granular_all|$ranks"
        else
          for style in $styles; do report "$feature" "LAMMPS $style|$ranks"; done
        fi
      done
    fi
  done
done
[ "$have_lmp" = 1 ] || echo "# lmp or mpirun not found: LAMMPS rows skipped (install the Debian package lammps)"
