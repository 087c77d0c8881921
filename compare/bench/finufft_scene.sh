#!/usr/bin/env bash
# jampack's spreader on the scene of FINUFFT's own spreader benchmark, to set beside its published
# rates (the peer the issue-2 target names; FINUFFT is not packaged for Debian, so it cannot run
# here, and the figures compared are the maintainers' own, on their machines):
#   3D, M = 8e6 uniform random points, fine grid 200^3 (1 point per fine cell), upsampling 2,
#   FINUFFT tol 1e-6 = ES width 7 (FINUFFT's rule w = ceil(log10(1/eps)) + 1, beta = 2.30 w).
# jampack --tol is the absolute error of each S value, not FINUFFT's relative l2 error of F:
# --tol 1e-4 plans the same width-7 sigma-2 kernel (eps_k = tol / 32), whose measured rms S error
# (1.1e-6 at N = 1e6, BENCHMARKS.md) is a relative l2 error of F of ~8e-7; --tol 1e-6 plans
# width 9 (F ~100x more accurate). FINUFFT spreads complex strengths, jampack the real unit
# weights of S(q) (half the arithmetic per point for the same width): the comparison is per task.
# Rate = points / (sort + spread), FINUFFT's "setpts + exec" of a spread-only plan.
#
#   bash compare/bench/finufft_scene.sh [BUILD_DIR] [WORK_DIR] [REPEATS]   (defaults: build, /tmp/jampack_bench, 5)
#
# Speed is measured here, not asserted.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/jampack_bench}
repeats=${3:-5}
mkdir -p "$work"
input="$work/random_8e6.h5"
[ -f "$input" ] || "$build/make_sq_input" random 8000000 "$input" >/dev/null
echo "# $(date -u +%F) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
# q_max 1.64 in the 188.2^3 box of make_sq_input (rho = 1.2): |h| <= 49, 99 modes, grid 200^3.
for tol in 1e-4 1e-6; do
  for threads in 1 2; do
    cmd="$build/bench_spread $input 1.64 $tol 2 $threads $repeats"
    echo "\$ $cmd"
    $cmd
  done
done
