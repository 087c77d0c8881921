// Fast flat-wall contacts: the law of reference/walls.hpp (LAMMPS `fix wall/gran granular ...
// zplane`, dem-model.md §3.6) over the particle arrays, OpenMP, one kernel per feature set. The
// law itself is the fast pair law (fast/contact_law.hpp, contact_response) with the wall as a
// body at rest: R_eff = R, m_eff = m, lever R; the feature dispatch is the pairs' one
// (dispatch_features). tests/test_contact_law.cpp pushes the same contact states through it and
// the reference law.
//
// Springs live in per-particle arrays in the current particle order (only the enabled slots), with
// the ids they belong to; when the caller re-orders the particles (spatial sorting) they are
// carried over by id. Each particle is independent, so forces are bitwise the same for any thread
// count; the total wall force is summed in fixed chunks of particles, then over chunks in order.
//
// Twin: reference/walls.hpp. Gate: compare/contacts_compare.hpp.
#pragma once
#include <cstdint>
#include <vector>

#include "core/contact_forces.hpp"
#include "core/contact_history.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"

namespace jampack::fast {

class WallKernel {
 public:
  WallKernel(const WallParams& walls, int threads = 0);

  // Adds wall forces and torques to `out` (force/torque sized for the particles), counts the wall
  // contacts and sums wall_force; springs advance by dt if update_history.
  void add(const Particles& particles, const std::vector<double>& mass, double dt,
           bool update_history, ContactForces& out);

  // Springs of the particles touching a wall at the last add, sorted by id (id_j = 0).
  std::vector<ContactHistoryRecord> history() const;
  // Replaces them (from a checkpoint); taken over at the next add.
  void set_history(std::vector<ContactHistoryRecord> records);

 private:
  void reorder(const Particles& p);
  template <Tangential T, bool Rolling, Twisting Tw>
  void forces(const Particles& p, const std::vector<double>& mass, double dt, bool update_history,
              ContactForces& out);

  WallParams walls_;
  Features features_;
  int threads_;
  std::vector<std::int64_t> id_;  // particle order of the arrays below
  std::vector<std::uint8_t> touching_;
  std::vector<double> xi_, xi_roll_, xi_twist_;
  std::vector<ContactHistoryRecord> pending_;
  bool pending_set_ = false;
};

}  // namespace jampack::fast
