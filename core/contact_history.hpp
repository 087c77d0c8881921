// The springs of one contact, by particle ids, as checkpoints and the kernels exchange them.
// Stored from the smaller id's side (id_i < id_j), as in LAMMPS and reference/contacts.hpp.
#pragma once
#include <cstdint>

namespace jampack {

// For a flat-wall contact id_i is the particle's id and id_j = 0 (no particle; LAMMPS ids are
// >= 1): one record per particle touching a wall.
struct ContactHistoryRecord {
  std::int64_t id_i = 0, id_j = 0;
  double xi[3] = {0, 0, 0};       // tangential spring, length
  double xi_roll[3] = {0, 0, 0};  // rolling spring, length
  double xi_twist = 0;            // twist angle, radians
};

}  // namespace jampack
