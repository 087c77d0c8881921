// Velocity Verlet for translating and rotating spheres, as LAMMPS `fix nve/sphere`
// (dem-model.md §3.4):
//   v += dt/2 F/m,  w += dt/2 tau/I  (I = 2/5 m R^2),  x += dt v,  forces,  second half-kick.
// The passes of sim::Run::step (sim/run.hpp), the one stepper of every run and of the gate; a
// barostat fuses the kick with its velocity scaling (half_kick_particle).
// The particle loops are element-wise (OpenMP, no reductions), so any thread count gives the
// same bits.
#pragma once
#include <vector>

#include "core/particles.hpp"
#include "sim/parallel_pass.hpp"

namespace jampack::sim {

// Rotation::off is for a scene whose forces carry no torque (frictionless pairs and walls, no
// rolling or twisting): the kick w += dt/2 * 0 / I would leave every spin as it is, so the loop
// leaves spins, torques and radii unread ("leave out what the scene does not need"); positions and
// velocities are the same bits as with Rotation::on.
enum class Rotation { on, off };

// One particle's half-kick, v_i += dt/2 F_i/m_i and, with Rotation::on, w_i += dt/2 tau_i/I_i
// (I = 2/5 m R^2): the body of half_kick, also of the barostat's passes that fuse a kick with
// their velocity scaling (the same bits as the separate passes).
template <Rotation rotation>
inline void half_kick_particle(Particles& p, const std::vector<double>& mass, double dt, long i) {
  const double inv_m = 1.0 / mass[i];
  if constexpr (rotation == Rotation::off) {
    for (int c = 0; c < 3; ++c) p.velocity[3 * i + c] += 0.5 * dt * p.force[3 * i + c] * inv_m;
  } else {
    const double inv_I = 1.0 / (0.4 * mass[i] * p.radius[i] * p.radius[i]);
    for (int c = 0; c < 3; ++c) {
      p.velocity[3 * i + c] += 0.5 * dt * p.force[3 * i + c] * inv_m;
      p.omega[3 * i + c] += 0.5 * dt * p.torque[3 * i + c] * inv_I;
    }
  }
}

// v += dt/2 F/m and, with Rotation::on, w += dt/2 tau/I.
inline void half_kick(Particles& p, const std::vector<double>& mass, double dt, Rotation rotation) {
  const long n = static_cast<long>(p.size());
  if (rotation == Rotation::off) {
    parallel_for_simd(n, particle_pass_team(n), [&](long i) { half_kick_particle<Rotation::off>(p, mass, dt, i); });
    return;
  }
  parallel_for_simd(n, particle_pass_team(n), [&](long i) { half_kick_particle<Rotation::on>(p, mass, dt, i); });
}

// x += dt v.
inline void drift(Particles& p, double dt) {
  const long n3 = static_cast<long>(3 * p.size());
  double* x = p.position.data();
  const double* v = p.velocity.data();
  parallel_for_simd(n3, particle_pass_team(n3 / 3), [=](long k) { x[k] += dt * v[k]; });
}

}  // namespace jampack::sim
