// When a per-particle pass of the integrator runs on the OpenMP team.
//
// The integrator's passes (half-kicks, the barostat's velocity scaling and remap, the kinetic
// sums, gravity, viscous damping) update each particle on its own, so running them in parallel
// changes no bits between thread counts; below about two thousand particles the fork and join of a
// parallel region cost more than the pass (core/parallel_for.hpp: the same threshold as the force
// kernels', so that a small state runs every pass of its step on one thread, with no OpenMP region).
// Above that, a pass left on one thread costs more than its own work: it reads the data the other
// threads' force slabs wrote, through the shared cache (BENCHMARKS.md). The fused barostat passes are the separate ones bit for bit on either side of
// the threshold (test_run) because VelocityScaling::apply spells its fused multiply-adds out
// (sim/nose_hoover.hpp). Every pass
// uses schedule(static) over the particles in order, so each thread touches the same particle
// range in every pass of every step (and the force kernel's slabs of a spatially sorted state
// roughly the same range): the data stays in that core's cache.
#pragma once
#include "core/parallel_for.hpp"

namespace jampack::sim {

// Particles up to which a per-particle pass runs on the calling thread alone.
inline constexpr long parallel_pass_min_particles = kernel_pass_min_particles;

// The team of a per-particle pass over n particles (core/parallel_for.hpp: one thread below the
// threshold, and then no OpenMP region at all).
inline int particle_pass_team(long n) { return pass_team(n, parallel_pass_min_particles); }

}  // namespace jampack::sim
