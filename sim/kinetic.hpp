// Kinetic energy and stress of a DEM state, as LAMMPS measures them for spheres:
//   K_ab = sum_i m_i v_a v_b + I_i w_a w_b,  I_i = 2/5 m_i R_i^2   (compute temp/sphere, vector)
//   sigma_ab = (K_ab + W_ab) / V                                    (compute pressure)
// with W_ab = sum over pairs of (r_ij)_a (F_ij)_b (ContactForces::virial; LAMMPS's xy, xz, yz
// components are W(0,1), W(0,2), W(1,2)). Energies: KE_trans = 1/2 sum m v^2,
// KE_rot = 1/2 sum I w^2. Units: the scene's (energy k sigma^2, stress k / sigma).
//
// Every sum is an ordered reduction: partial sums over fixed blocks of particles, added in block
// order, so the bits do not depend on the thread count (the barostat feeds them back into the
// box, so a thread-dependent rounding would make runs differ).
#pragma once
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"
#include "core/protocol.hpp"
#include "sim/parallel_pass.hpp"

namespace jampack::sim {

struct KineticSums {
  Eigen::Matrix3d tensor = Eigen::Matrix3d::Zero();  // K_ab, translation + rotation
  double translational = 0;                          // 1/2 sum m v^2
  double rotational = 0;                             // 1/2 sum I w^2
};

// Needs velocities; spins and radii when rotation is true (else the spins are taken as zero).
KineticSums kinetic_sums(const Particles& p, const std::vector<double>& mass, bool rotation = true);

// kinetic_sums of the state that update(i) leaves, update(i) changing the velocity (and spin) of
// particle i only (a half-kick, a barostat's velocity scaling), in the same pass over the
// particles: each block runs update over its particles, then sums them. The same values summed in
// the same order as update over all particles followed by kinetic_sums.
template <class Update>
KineticSums kinetic_sums_after(Particles& p, const std::vector<double>& mass, bool rotation,
                               Update&& update);

namespace detail {
constexpr long kinetic_block = 2048;  // particles per partial sum (fixed: the reduction order)
// Per block: K_xx K_yy K_zz K_xy K_xz K_yz (translation + rotation), sum m v^2, sum I w^2.
using KineticPartial = std::array<double, 8>;
KineticPartial kinetic_block_sums(const Particles& p, const std::vector<double>& mass,
                                  bool rotation, long begin, long end);
KineticSums combine(const std::vector<KineticPartial>& parts);
}  // namespace detail

template <class Update>
KineticSums kinetic_sums_after(Particles& p, const std::vector<double>& mass, bool rotation,
                               Update&& update) {
  const long n = static_cast<long>(p.size());
  const long blocks = (n + detail::kinetic_block - 1) / detail::kinetic_block;
  std::vector<detail::KineticPartial> part(blocks);
  parallel_for(blocks, particle_pass_team(n), [&](long b) {
    const long begin = b * detail::kinetic_block, end = std::min(n, begin + detail::kinetic_block);
    for (long i = begin; i < end; ++i) update(i);
    part[b] = detail::kinetic_block_sums(p, mass, rotation, begin, end);
  });
  return detail::combine(part);
}

// 1/2 sum m v^2 over the particles with at least min_contacts contacts (contacts: one number per
// particle, ContactForces::contacts), and how many they are: the kinetic energy of the load-bearing
// particles, without the rattlers. Summed in particle order.
struct NonRattlerKinetic {
  double translational = 0;
  std::size_t particles = 0;
};
NonRattlerKinetic non_rattler_kinetic(const Particles& p, const std::vector<double>& mass,
                                      const std::vector<int>& contacts, int min_contacts);

// sigma = (K + W) / V.
inline Eigen::Matrix3d stress_tensor(const Box& box, const Eigen::Matrix3d& kinetic,
                                     const Eigen::Matrix3d& virial) {
  return (kinetic + virial) / box.volume();
}

// The compress stop rule's stress deviation, over the components the barostat controls (a box
// that cannot shear cannot relax a jammed packing's shear stress, which stays at a few 1e-2 P):
//   tri:   ||sigma - P I||_F / P, the paper's deck: sqrt(sum_a (s_aa - P)^2 + 2 (s_xy^2 + s_xz^2 + s_yz^2)) / P;
//   aniso: the normal stresses, sqrt(sum_a (s_aa - P)^2) / P;
//   iso:   the pressure, |tr(sigma)/3 - P| / P.
double relative_stress_deviation(const Eigen::Matrix3d& sigma, double target_pressure, Couple couple);

// Total sphere volume over the box volume (4/3 pi R^3 summed in particle order).
double packing_fraction(const Particles& p, const Box& box);

// Stress of a DEM state as LAMMPS `compute pressure` with `temp/sphere`: (K + W) / V with
// K_ab = sum m v_a v_b + I w_a w_b (I = 2/5 m R^2) and W the pair virial.
Eigen::Matrix3d pressure_tensor(const Snapshot& s, const std::vector<double>& mass,
                                const Eigen::Matrix3d& virial);

}  // namespace jampack::sim
