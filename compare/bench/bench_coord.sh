#!/usr/bin/env bash
# Window counts and g(r) of large packings (issue 19 §7, BENCHMARKS.md): jampack coord (fast,
# exact, gated) at W = 8, 16, 32 and jampack rdf to r = 10, next to the reference's time
# extrapolated from the gate's sample, and to scipy's cKDTree query_ball_point counts (the script
# a user would write; cKDTree's periodic boxsize is orthorhombic only, so it gets the packing's
# edges without its small tilts: timing, not an exact count), and g(r) next to LAMMPS's compute rdf
# (the paper's engine: pair_style zero 10 for a 10-sigma neighbour list, 500 bins to r = 10,
# run 0; the wall time of the whole lmp process, reading included, on 1 and on 2 MPI ranks).
#
#   bash compare/bench/bench_coord.sh [BUILD_DIR] [WORK_DIR]      (defaults: build, /tmp/jampack_bench_coord)
#   REPS="3 4" THREADS="1 2" SCIPY=1 LAMMPS=1 bash compare/bench/bench_coord.sh    (N = 4000 rep^3)
#
# Input: the LAMMPS-jammed packing cases/packings/jam_N4000_mus0.3.data.gz (phi = 0.584, tilts
# below 0.05) replicated rep^3 times (make_sq_input replicate). One run per configuration; every
# command is printed.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/jampack_bench_coord}
reps=${REPS:-"3"}
threads_list=${THREADS:-"1 2"}
scipy=${SCIPY:-1}
lammps=${LAMMPS:-1}
src=$(cd "$(dirname "$0")/../.." && pwd)
jp=$(cd "$build" && pwd)/jampack
mk=$(cd "$build" && pwd)/make_sq_input
mkdir -p "$work"
cd "$work"
[ -f jam_N4000_mus0.3.data ] || zcat "$src/cases/packings/jam_N4000_mus0.3.data.gz" > jam_N4000_mus0.3.data
echo "# $(date -u +%F) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
for rep in $reps; do
  in=jam_rep$rep.h5
  [ -f "$in" ] || "$mk" replicate jam_N4000_mus0.3.data "$rep" "$rep" "$rep" "$in" > /dev/null
  n=$((4000 * rep * rep * rep))
  for t in $threads_list; do
    cmd="$jp coord $in --W 8,16,32 --threads $t -o coord.csv"
    out=$(/usr/bin/time -f 'maxrss_kb %M' $cmd 2>&1)
    count=$(echo "$out" | sed -n 's/.*count \([0-9.]*\) s.*/\1/p')
    check=$(echo "$out" | sed -n 's/.*check \([0-9.]*\) s.*/\1/p')
    rss=$(echo "$out" | sed -n 's/^maxrss_kb //p')
    ref=$(awk -v c=$check -v n=$n 'BEGIN { printf "%.0f", c / 256 * n }')
    total=$(echo "$out" | sed -n 's/.*total \([0-9.]*\) s.*/\1/p')
    echo "coord  N=$n threads=$t W=8,16,32: fast ${count} s, total ${total} s with reading, gate and writing (peak RSS $((rss / 1024)) MB); reference ~${ref} s (the gate's 256 particles x N/256) | (cd $work && $cmd)"
    cmd="$jp rdf $in --rmax 10 --dr 0.02 --threads $t -o rdf.csv"
    out=$(/usr/bin/time -f 'maxrss_kb %M' $cmd 2>&1)
    rss=$(echo "$out" | sed -n 's/^maxrss_kb //p')
    echo "rdf    N=$n threads=$t r_max=10: histogram $(echo "$out" | sed -n 's/.*histogram \([0-9.]*\) s.*/\1/p') s, total $(echo "$out" | sed -n 's/.*total \([0-9.]*\) s.*/\1/p') s (peak RSS $((rss / 1024)) MB) | (cd $work && $cmd)"
  done
  if [ "$lammps" = 1 ]; then
    [ -f jam_rep$rep.data ] || "$jp" convert "$in" jam_rep$rep.data > /dev/null
    cat > in.rdf <<LMP
units lj
atom_style sphere
boundary p p p
read_data jam_rep$rep.data
pair_style zero 10.0
pair_coeff * *
neighbor 0.0 bin
neigh_modify one 10000 page 2000000
compute g all rdf 500
fix g all ave/time 1 1 1 c_g[*] file rdf_lammps.txt mode vector
run 0
LMP
    for t in $threads_list; do
      cmd="mpirun --allow-run-as-root --oversubscribe -np $t lmp -in in.rdf -log none -screen none"
      start=$(date +%s.%N)
      $cmd
      wall=$(awk -v a=$start -v b=$(date +%s.%N) 'BEGIN { printf "%.2f", b - a }')
      echo "lammps N=$n ranks=$t compute rdf r_max=10 (500 bins): ${wall} s | (cd $work && $cmd)"
    done
  fi
  if [ "$scipy" = 1 ]; then
    for t in $threads_list; do
      cat > ckdtree.py <<PY
import time, h5py, numpy as np
from scipy.spatial import cKDTree
f = h5py.File('$in', 'r')
x = f['particles/all/position/value'][0]
edges = f['particles/all/box/edges/value'][0]
origin = f['particles/all/box/offset/value'][0]
L = np.array([edges[0][0], edges[1][1], edges[2][2]])
x = np.mod(x - origin, L)
t0 = time.time()
tree = cKDTree(x, boxsize=L)
for r in (4.0, 8.0, 16.0):
    n = tree.query_ball_point(x, r, return_length=True, workers=$t)
print(f"{time.time() - t0:.1f}")
PY
      echo "scipy  N=$n workers=$t cKDTree query_ball_point r = 4, 8, 16: $(/usr/bin/python3 ckdtree.py) s | (cd $work && /usr/bin/python3 ckdtree.py)"
    done
  fi
done
