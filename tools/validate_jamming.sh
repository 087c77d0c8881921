#!/usr/bin/env bash
# Jammed packings of the small cases over seeds: jampack run and the exported deck in LAMMPS from
# the same random centres (RESULTS.md, "Jammed packings").
#
#   tools/validate_jamming.sh WORK [N] [SEEDS] [CASES] [ENGINES]
#     WORK     folder for the runs (one sub-folder each) and WORK/results.csv
#     N        1000 (default) or 4000: cases/small/jam_<CASE>_N<N>.toml; any other N takes the
#              N = 4000 case with its [initial] n replaced (the time-to-jam benchmark of
#              BENCHMARKS.md runs N = 10000 with THREADS=2 RANKS=2)
#     SEEDS    "1 2 3" (default): [run] seed of each run
#     CASES    "mus0.0 mus0.3 all0.3" (default)
#     ENGINES  "jampack lammps" (default)
#   Environment: GAMMA_N (replaces the case's gamma_n), PDAMP (replaces pdamp), MAX_STEPS
#   (replaces the compress stages' max_steps: mu_s = 0 at N = 4000 needs more than the small
#   cases' 2e6 to meet the stop rule), THREADS (jampack threads, default 1), RANKS (LAMMPS MPI
#   ranks, default 1), JAMPACK (default build/jampack).
#
# Every packing is measured the same way, whichever engine made it: Z, the non-rattler Z and the
# rattler fraction from `jampack forces FINAL.data --stress` (contacts per sphere; rattler = fewer
# than 4 contacts, 2 with rolling resistance, one pass, as jampack run's thermo.csv), phi_J and
# the steps to the stop rule (of the last stage) from the engine's own output, phi after 1e5 and
# 2e5 steps of the first compress stage from its thermo rows. One row per run is appended to WORK/results.csv:
#   case,N,seed,engine,gamma_n,pdamp,phi_J,Z,Z_nonrattler,rattler_fraction,steps,phi_1e5,phi_2e5,wall_s
# A run whose folder already holds a final.data is measured again, not rerun.
set -euo pipefail
[[ $# -ge 1 && $# -le 5 ]] || { sed -n 2,14p "$0" >&2; exit 2; }
work=$1
n=${2:-1000}
seeds=${3:-"1 2 3"}
cases=${4:-"mus0.0 mus0.3 all0.3"}
engines=${5:-"jampack lammps"}
src=$(cd "$(dirname "$0")/.." && pwd)
jp=$(realpath "${JAMPACK:-$src/build/jampack}")
threads=${THREADS:-1}
ranks=${RANKS:-1}
mkdir -p "$work"
results=$work/results.csv
[ -f "$results" ] || echo "case,N,seed,engine,gamma_n,pdamp,phi_J,Z,Z_nonrattler,rattler_fraction,steps,phi_1e5,phi_2e5,wall_s" > "$results"

# Z, Z of the non-rattlers and the rattler fraction of a data file: "Z Znr fraction".
contacts() {  # case data
  local min=4
  grep -q '^rolling *= *"sds"' "$1" && min=2
  "$jp" forces "$2" --case "$1" --kernel fast --threads "$threads" --stress -o "$work/forces.csv" > /dev/null
  awk -F, -v min=$min '
    /^#/ { next }
    !col { for (k = 1; k <= NF; ++k) if ($k == "z") col = k; next }
    { z = $col; n++; total += z; if (z < min) r++; else { nr++; nrz += z } }
    END { printf "%.4f %.4f %.4f", total / n, nr ? nrz / nr : 0, r / n }' "$work/forces.csv"
}

n_line="s/^n = .*/n = $n/"  # the case's [initial] n
for c in $cases; do
  base=$src/cases/small/jam_${c}_N$n.toml
  [ -f "$base" ] || base=$src/cases/small/jam_${c}_N4000.toml
  [ -f "$base" ] || { echo "no case file $base" >&2; exit 2; }
  for seed in $seeds; do
    tag=${c}_N${n}_s$seed${GAMMA_N:+_gn$GAMMA_N}${PDAMP:+_pd$PDAMP}${MAX_STEPS:+_max$MAX_STEPS}
    case_file=$work/$tag.toml
    sed -e "s/^seed = .*/seed = $seed/" -e "$n_line" \
        ${GAMMA_N:+-e "s/^gamma_n = .*/gamma_n = $GAMMA_N/"} \
        ${PDAMP:+-e "s/^pdamp = .*/pdamp = $PDAMP/"} \
        ${MAX_STEPS:+-e "s/^max_steps = .*/max_steps = $MAX_STEPS/"} "$base" > "$case_file"
    gn=$(sed -n 's/^gamma_n = //p' "$case_file" | head -1)
    pd=$(sed -n 's/^pdamp = //p' "$case_file" | head -1)
    for engine in $engines; do
      dir=$work/${tag}_$engine
      start=$(date +%s)
      if [ "$engine" = jampack ]; then
        [ -f "$dir/final.data" ] || "$jp" run "$case_file" -o "$dir" --threads "$threads" > "$dir.out" 2>&1
        final=$(grep '^final:' "$dir/run.log")
        phi=$(echo "$final" | sed 's/.*phi = \([0-9.]*\),.*/\1/')
        steps=$(awk -F, '!/^#/ && $1 ~ /^[0-9]+$/ { s = $2 } END { print s }' "$dir/thermo.csv")
        at() { awk -F, -v s=$1 '!/^#/ && $1 == 2 && $2 == s { print $13 }' "$dir/thermo.csv"; }
      else
        if [ ! -f "$dir/final.data" ]; then
          "$jp" export lammps "$case_file" "$dir" > /dev/null
          (cd "$dir" && mpirun --allow-run-as-root --oversubscribe -np "$ranks" lmp -in in.lammps \
             -log log.lammps -screen none)
        fi
        # Thermo rows: "Step Time ke rot p1..p6 vol phi ..." (phi is column 12).
        rows() { awk '/^ *Step +Time/ { on = 1; block++; next } /^Loop time/ { on = 0 }
                      on && $1 ~ /^[0-9]+$/ { print block, $0 }' "$dir/log.lammps"; }
        last_block=$(rows | tail -1 | cut -d' ' -f1)
        phi=$(rows | awk -v b=$last_block '$1 == b { p = $13 } END { printf "%.6f", p }')
        steps=$(rows | awk -v b=$last_block '$1 == b { s = $2 } END { print s }')
        at() { rows | awk -v s=$1 '$1 == 2 && $2 == s { printf "%.6f", $13 }'; }
      fi
      read -r z znr rattlers <<< "$(contacts "$case_file" "$dir/final.data")"
      wall=$(( $(date +%s) - start ))
      row="$c,$n,$seed,$engine,$gn,$pd,$phi,$z,$znr,$rattlers,$steps,$(at 100000),$(at 200000),$wall"
      echo "$row" | tee -a "$results"
    done
  done
done
