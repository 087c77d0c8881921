// When a per-particle pass of the integrator runs on the OpenMP team.
//
// The integrator's passes (half-kicks, the barostat's velocity scaling and remap, the kinetic
// sums, gravity, viscous damping) update each particle on its own, so running them in parallel
// changes no bits between thread counts; below a few hundred particles the fork and join of a
// parallel region cost more than the pass. Above that, a pass left on one thread costs more than
// its own work: it reads the data the other threads' force slabs wrote, through the shared cache
// (BENCHMARKS.md). The fused barostat passes are the separate ones bit for bit on either side of
// the threshold (test_run) because VelocityScaling::apply spells its fused multiply-adds out
// (sim/nose_hoover.hpp). Every pass
// uses schedule(static) over the particles in order, so each thread touches the same particle
// range in every pass of every step (and the force kernel's slabs of a spatially sorted state
// roughly the same range): the data stays in that core's cache.
#pragma once

namespace jampack::sim {

// Particles below which a per-particle pass runs on the calling thread alone.
inline constexpr long parallel_pass_min_particles = 256;

}  // namespace jampack::sim
