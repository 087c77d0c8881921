// The paper's dilute start: n sphere centres uniform in a periodic cube at packing fraction phi0,
// overlaps allowed (as LAMMPS `create_atoms random` without overlap checks), zero velocities and
// spins, ids 1..n, type 1. Diameters d, or uniform in [d(1-p), d(1+p)] with polydispersity p.
// The cube has its lower corner at the origin and edge L = (sum pi/6 d_i^3 / phi0)^(1/3); it is a
// triclinic box with zero tilts, so that a `tri` barostat may shear it.
//
// Random numbers: std::mt19937_64 seeded with `seed` (its sequence is fixed by the C++ standard),
// mapped to [0,1) as (x >> 11) 2^-53; per sphere, first its diameter (if polydisperse), then x, y,
// z fractions. Same seed, same state, on every platform and thread count.
#pragma once
#include <cstdint>

#include "core/contact_params.hpp"
#include "core/particles.hpp"

namespace jampack::sim {

Snapshot random_start(std::int64_t n, double phi0, const ParticleParams& particles,
                      std::uint64_t seed);

}  // namespace jampack::sim
