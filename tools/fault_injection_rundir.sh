#!/usr/bin/env bash
# Fault injection for `jampack run` directories: interrupts (SIGINT, SIGTERM or kill -9, at a
# uniform random moment) a fresh run into an empty directory, a fresh `--overwrite` run into a
# directory holding an earlier run of another case, and a continuation (`--restart`), TRIALS of
# each. After every interrupt the directory must hold exactly one run: every run file in it names
# the same case checksum (thermo.csv's "# case:", run.log's "case file:", the "case:" provenance of
# final.*, checkpoint.h5 and snapshots.h5), or, for --overwrite, the earlier run byte for byte. Then,
# where a checkpoint of an unfinished run exists, `--restart` must end in the uninterrupted run's
# final state and thermo rows, byte for byte (final.data and thermo.csv without their # lines).
#
#   bash tools/fault_injection_rundir.sh [BUILD_DIR] [TRIALS] [WORK_DIR]
#
# Prints one line per failure and a summary; exits non-zero if any trial failed. Results:
# RELIABILITY.md ("Run directories under interrupts").
set -euo pipefail
build=${1:-build}
trials=${2:-50}
work=${3:-/tmp/jampack_fault_injection_rundir}
root=$(cd "$(dirname "$0")/.." && pwd)
jampack=$(cd "$build" && pwd)/jampack
rm -rf "$work" && mkdir -p "$work"
cd "$work"
write_case() {  # NAME MAX_STEPS
  cat > "$1" <<EOT
[interaction]
kn = 1.0
damping = "mass_velocity"
gamma_n = 0.2
tangential = "linear_history"
kt = 0.2857142857142857
xgamma_t = 0.5
mu_s = 0.3
[particles]
diameter = 1.0
density = 1.909859317102744
[run]
dt = 0.03
[initial]
file = "$root/tests/data/jam_N1000_mus0.3.data"
[[stage]]
kind = "relax"
gamma = 0.0
steps = 300
[[stage]]
kind = "compress"
barostat = "nose_hoover"
couple = "tri"
pressure = 1e-5
pdamp = 12.0
ptemp = 0.01
drag = 0.2
ke_tol = 1e-30
p_tol = 1e-30
max_steps = $2
[output]
thermo_every = 250
checkpoint_every_steps = 400
snapshots = [0, 1000, 3000]
EOT
}
write_case case.toml 5000
write_case earlier.toml 3000
strip() { grep -v '^#' "$1" | grep -v '^LAMMPS data file' || true; }
crc() { printf 'crc32:%s' "$(/usr/bin/python3 -c "import zlib,sys; print('%08x' % zlib.crc32(open(sys.argv[1],'rb').read()))" "$1")"; }
case_crc=$(crc case.toml)
earlier_crc=$(crc earlier.toml)
run_files=(thermo.csv final.h5 final.data checkpoint.h5 snapshots.h5 run.log)

start=$(date +%s.%N)
"$jampack" run case.toml -o full --threads 1 > /dev/null 2>&1
duration=$(echo "$(date +%s.%N) - $start" | bc -l)
strip full/final.data > full_final.txt
strip full/thermo.csv > full_thermo.txt
start=$(date +%s.%N)
"$jampack" run case.toml -o full_nocheck --threads 1 --no-check > /dev/null 2>&1
duration_nocheck=$(echo "$(date +%s.%N) - $start" | bc -l)
"$jampack" run earlier.toml -o earlier --threads 1 --no-check > /dev/null 2>&1
(cd earlier && md5sum "${run_files[@]}") > earlier.md5
echo "uninterrupted run: ${duration} s with the gate, ${duration_nocheck} s without; interrupts at uniform moments in [0, d]"

fail=0
declare -A outcome
note() { outcome[$1]=$(( ${outcome[$1]:-0} + 1 )); }
bad() { echo "FAILED $1"; fail=$((fail + 1)); }

# The checksums the run files of DIR carry: one line per distinct checksum found.
checksums_in() {
  local dir=$1 f
  for f in "${run_files[@]}"; do
    [[ -f $dir/$f ]] || continue
    grep -a -o -E 'crc32:[0-9a-f]{8}' "$dir/$f" | grep -E "^($case_crc|$earlier_crc)$" | sort -u | sed "s|^|$f |"
  done
}

# One run in DIR: every file names the same case checksum (the input file's crc is another one,
# filtered out above). Prints which: new, earlier, empty; or "mixed".
which_run() {
  local dir=$1 sums
  sums=$(checksums_in "$dir" | awk '{print $2}' | sort -u)
  local present=0 f
  for f in "${run_files[@]}"; do [[ -f $dir/$f ]] && present=1; done
  if [[ $present -eq 0 ]]; then echo empty; return; fi
  case "$sums" in
    "$case_crc") echo new ;;
    "$earlier_crc") echo earlier ;;
    "") echo unlabelled ;;
    *) echo mixed ;;
  esac
}

# Continues DIR from its checkpoint to the end; must equal the uninterrupted run.
finish_and_compare() {
  local dir=$1 label=$2
  if ! "$jampack" run case.toml -o "$dir" --threads 2 --restart "$dir/checkpoint.h5" > "$dir.restart.log" 2>&1; then
    if grep -q "its run is complete" "$dir.restart.log"; then
      if cmp -s <(strip "$dir/final.data") full_final.txt && cmp -s <(strip "$dir/thermo.csv") full_thermo.txt; then
        note "$label: interrupted after the end (the uninterrupted end)"
      else
        bad "$label: a run that completed differs from the uninterrupted one"
      fi
      return
    fi
    bad "$label: --restart failed: $(tail -1 "$dir.restart.log")"; return
  fi
  if cmp -s <(strip "$dir/final.data") full_final.txt && cmp -s <(strip "$dir/thermo.csv") full_thermo.txt; then
    note "$label: restarted to the identical end"
  else
    bad "$label: the restart did not end in the uninterrupted final state / thermo rows"
  fi
}

interrupt() {  # D ARGS...: start jampack run ARGS, interrupt it at a uniform random moment in [0, D]
  local delay sig pid span=$1
  shift
  delay=$(awk -v d="$span" -v s="$RANDOM" 'BEGIN { srand(s); printf "%.4f", rand() * d }')
  sig=$(( RANDOM % 3 )); sig=${sig/0/INT}; sig=${sig/1/TERM}; sig=${sig/2/KILL}
  "$jampack" run "$@" > last.log 2>&1 & pid=$!
  sleep "$delay"
  kill -"$sig" "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}

for ((t = 1; t <= trials; t++)); do
  # 1. A fresh run into an empty directory.
  rm -rf A A.restart.log
  interrupt "$duration" case.toml -o A --threads 1
  w=$(which_run A)
  case $w in
    empty) note "fresh: nothing written (interrupted before the first step)" ;;
    new) if [[ -f A/checkpoint.h5 ]]; then finish_and_compare A fresh; else note "fresh: one run, no checkpoint yet"; fi ;;
    *) bad "trial $t fresh: the directory holds '$w': $(checksums_in A | tr '\n' ';')" ;;
  esac

  # 2. --overwrite into a directory holding the earlier run.
  rm -rf B B.restart.log && cp -r earlier B
  interrupt "$duration" case.toml -o B --threads 1 --overwrite
  w=$(which_run B)
  case $w in
    earlier)
      present=$(cd B && ls "${run_files[@]}" 2>/dev/null | wc -l)
      if (cd B && md5sum -c --quiet --ignore-missing ../earlier.md5 > /dev/null 2>&1); then
        if [[ $present -eq 6 ]]; then note "overwrite: the earlier run untouched"; else note "overwrite: killed while removing the earlier run (its log and rows remain)"; fi
      else bad "trial $t overwrite: the earlier run's files changed"; fi ;;
    empty) note "overwrite: earlier removed, nothing new yet" ;;
    new) if [[ -f B/checkpoint.h5 ]]; then finish_and_compare B overwrite; else note "overwrite: the new run only, no checkpoint yet"; fi ;;
    *) bad "trial $t overwrite: the directory holds '$w': $(checksums_in B | tr '\n' ';')" ;;
  esac

  # 3. A continuation interrupted: from a checkpoint of the new run (taken by SIGTERM halfway).
  rm -rf C C.restart.log
  "$jampack" run case.toml -o C --threads 1 --no-check > /dev/null 2>&1 & pid=$!
  sleep "$(echo "0.5 * $duration_nocheck" | bc -l)"; kill -TERM "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true
  if [[ ! -f C/checkpoint.h5 ]]; then note "continue: no checkpoint to continue"; continue; fi
  interrupt "$(echo "0.6 * $duration_nocheck" | bc -l)" case.toml -o C --threads 2 --no-check --restart C/checkpoint.h5
  w=$(which_run C)
  if [[ $w != new ]]; then bad "trial $t continue: the directory holds '$w'"; continue; fi
  finish_and_compare C continue
done
for k in "${!outcome[@]}"; do echo "$k: ${outcome[$k]}"; done | sort
echo "trials: $trials of each kind; failed: $fail"
[[ $fail -eq 0 ]]
