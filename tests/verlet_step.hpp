// One velocity-Verlet step with the force computation as a parameter: for tests of a contact
// kernel on its own (analytic collisions, stability, LAMMPS oracles), without sim::Run's list
// re-sorting. Runs and the gate step with sim::Run (sim/run.hpp); this is the same sequence of
// sim/verlet.hpp passes (kick, drift, forces, kick).
#pragma once
#include <vector>

#include "core/particles.hpp"
#include "sim/verlet.hpp"

namespace jampack::sim {

template <class ComputeForces>
void velocity_verlet_step(Particles& p, const std::vector<double>& mass, double dt,
                          ComputeForces&& compute_forces, Rotation rotation = Rotation::on) {
  half_kick(p, mass, dt, rotation);
  drift(p, dt);
  compute_forces(p);
  half_kick(p, mass, dt, rotation);
}

}  // namespace jampack::sim
