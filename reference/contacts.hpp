// Reference granular contact forces: all pairs, O(N^2), minimum image, history in a map keyed by
// the particle-id pair. Written to be read against LAMMPS `pair_style granular` (2022-01-06,
// dem-model.md §1); every step cites the equation it implements.
//
// Conventions (dem-model.md §1.1): for a pair (i, j) the particle with the smaller id is i;
// r_ij = x_i - x_j (minimum image), n = r_ij / |r_ij| points from j to i, overlap
// delta = R_i + R_j - |r_ij| > 0 in contact. Forces are on i; j receives the opposite.
// The pair history (tangential spring xi, rolling spring xi_r, twist angle xi_tw) is stored from
// i's side and erased when the pair separates.
//
// Twin: fast/contacts.hpp (cell list + Verlet list). Gate: compare/contacts_compare.hpp.
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "core/box.hpp"
#include "core/contact_forces.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"
#include "reference/contact_law.hpp"

namespace jampack::reference {

using HistoryMap = std::map<std::pair<std::int64_t, std::int64_t>, PairHistory>;

using jampack::ContactForces;

// Forces and torques of every contact. Needs particles.radius, .velocity, .omega and `mass`
// (one per particle). With update_history the springs advance by one step dt (as in every LAMMPS
// force call but the first of a run); without, they are read only.
// With per_particle_virial, also fills ContactForces::particle_virial. Without periodic_z (a bed
// between z walls) pairs are joined by their in-plane minimum image only (Box::minimum_image_xy).
// box_rate: the box velocity H_dot (Lees-Edwards, sim/shear.hpp): for r_ij = x_i - x_j + H n the
// image of j moves at v_j - H_dot n, so the relative velocity is v_i - v_j + H_dot n (zero: none).
ContactForces contact_forces(const Box& box, const Particles& particles,
                             const std::vector<double>& mass, const InteractionParams& law,
                             HistoryMap& history, double dt, bool update_history,
                             bool per_particle_virial = false, bool periodic_z = true,
                             const Eigen::Matrix3d& box_rate = Eigen::Matrix3d::Zero());

}  // namespace jampack::reference
