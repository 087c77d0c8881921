// Reference flat-wall contacts: LAMMPS `fix wall/gran granular ... zplane lo hi` (2022-01-06;
// dem-model.md §3.6), written to be read against the pair law of reference/contacts.cpp.
//
// A particle at height z meets the nearer wall: dz = z - z_lower if that is smaller than
// z_upper - z, else dz = -(z_upper - z) (a missing wall is infinitely far). It touches when
// dz^2 <= R^2 (LAMMPS: no contact iff dz^2 > R^2); then r = |dz|, n = dz / r (from the wall to the
// particle), overlap delta = R - r, and the pair law applies with the wall as a second body at
// rest, never rotating, infinitely heavy and flat: m_eff = m_i, R_eff = R_i, and the torque lever
// of the tangential force is the full radius R_i (not R - delta/2 as between particles).
// One history per particle (the springs of its wall contact), erased when it leaves the wall.
// Forces go into ContactForces::force/torque, n_wall_contacts and wall_force; not into the pair
// virial or the contact numbers.
//
// Twin: fast/walls.hpp. Gate: compare/contacts_compare.hpp.
#pragma once
#include <cstdint>
#include <map>
#include <vector>

#include "core/contact_forces.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"
#include "reference/contacts.hpp"

namespace jampack::reference {

using WallHistoryMap = std::map<std::int64_t, PairHistory>;  // by particle id

// Adds the wall forces and torques of every particle to `out` (sized for the particles).
void add_wall_forces(const WallParams& walls, const Particles& particles,
                     const std::vector<double>& mass, WallHistoryMap& history, double dt,
                     bool update_history, ContactForces& out);

}  // namespace jampack::reference
