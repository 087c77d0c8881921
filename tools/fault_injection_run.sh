#!/usr/bin/env bash
# Fault injection for `jampack run` checkpoints: `kill -9` at random moments of a run that writes
# a checkpoint every 200 steps, then `--restart` from whatever checkpoint.h5 is there. Every
# trial must end in the final state of the uninterrupted run, byte for byte (final.data without
# its provenance lines), whichever checkpoint survived: the last one is always complete.
#
#   bash tools/fault_injection_run.sh [BUILD_DIR] [TRIALS] [WORK_DIR]
#
# Prints one line per outcome and exits non-zero if any trial failed. Results: RELIABILITY.md.
set -euo pipefail
build=${1:-build}
trials=${2:-20}
work=${3:-/tmp/jampack_fault_injection_run}
root=$(cd "$(dirname "$0")/.." && pwd)
jampack=$(cd "$build" && pwd)/jampack
rm -rf "$work" && mkdir -p "$work"
cd "$work"
cat > case.toml <<EOT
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
kind = "compress"
barostat = "nose_hoover"
couple = "tri"
pressure = 1e-5
pdamp = 12.0
ptemp = 0.01
drag = 0.2
ke_tol = 1e-30
p_tol = 1e-30
max_steps = 4000
[output]
thermo_every = 500
checkpoint_every_steps = 200
EOT
strip() { grep -v '^#' "$1" | grep -v '^LAMMPS data file'; }
start=$(date +%s.%N)
"$jampack" run case.toml -o full --threads 1 --no-check > /dev/null 2>&1
end=$(date +%s.%N)
duration=$(echo "$end - $start" | bc -l)
strip full/final.data > full.txt
echo "uninterrupted run: ${duration} s; killing at uniform random moments in [0.1 d, 0.9 d]"
same=0; bad=0; none=0
for ((t = 1; t <= trials; t++)); do
  rm -rf out
  delay=$(awk -v d="$duration" -v s="$RANDOM" 'BEGIN { srand(s); printf "%.4f", (0.1 + 0.8 * rand()) * d }')
  "$jampack" run case.toml -o out --threads 1 --no-check > /dev/null 2>&1 & pid=$!
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  if [[ ! -f out/checkpoint.h5 ]]; then
    none=$((none + 1))
    continue
  fi
  if "$jampack" run case.toml -o out --threads 2 --no-check --restart out/checkpoint.h5 > restart.log 2>&1 &&
     cmp -s <(strip out/final.data) full.txt; then
    same=$((same + 1))
  else
    bad=$((bad + 1))
    echo "trial $t (kill at ${delay} s): the restart did not end in the uninterrupted final state"
    tail -3 restart.log
  fi
done
echo "trials: $trials; restarted to the identical final state: $same; killed before the first checkpoint: $none; failed: $bad"
[[ $bad -eq 0 ]]
