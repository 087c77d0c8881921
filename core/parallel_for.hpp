// Loops over [0, n) on an OpenMP team, or on the calling thread with no OpenMP region at all.
//
// libgomp makes a system call (a futex wake) at every parallel region it runs: also for a team of
// one thread, and also for a region whose `if` clause is false. Where system calls are slow (about
// 1 us each in the 2-core VM of BENCHMARKS.md, "2026-12-25: OpenMP regions at small N") that costs
// more than a per-particle pass over a few hundred particles, and a step runs about ten passes.
// So a pass that should not be parallel is a plain loop here, not a region with a false `if`.
//
// Every use keeps schedule(static) over the items in order and bodies that touch only their own
// item (or, in the reductions, max and a NaN-or-zero sum), so the results are the same bits on
// either branch and for any team size.
#pragma once
#include <omp.h>

namespace jampack {

// The team of a pass over n items: one thread when n <= min_items, else `threads` (0: the OpenMP
// default, omp_get_max_threads()).
inline int pass_team(long n, long min_items, int threads = 0) {
  if (n <= min_items) return 1;
  return threads > 0 ? threads : omp_get_max_threads();
}

// Particles up to which the force kernels (pairs, walls, the list's displacement test) and the
// integrator's passes (sim/parallel_pass.hpp) run on the calling thread: in the 2-core VM two
// threads overtook one between 3000 and 4000 dilute spheres (BENCHMARKS.md, "2026-12-25: OpenMP
// regions at small N"); 2048 leaves dense states, whose steps cost more per sphere, their team.
inline constexpr long kernel_pass_min_particles = 2048;

// body(i) for i in [0, n) on `team` threads (schedule(static)); team <= 1: a plain loop.
template <class Body>
inline void parallel_for(long n, int team, Body&& body) {
  if (team <= 1) {
    for (long i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp parallel for num_threads(team) schedule(static)
  for (long i = 0; i < n; ++i) body(i);
}

// The same for bodies written to vectorise (`omp simd` on either branch).
template <class Body>
inline void parallel_for_simd(long n, int team, Body&& body) {
  if (team <= 1) {
#pragma omp simd
    for (long i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp parallel for simd num_threads(team) schedule(static)
  for (long i = 0; i < n; ++i) body(i);
}

}  // namespace jampack
