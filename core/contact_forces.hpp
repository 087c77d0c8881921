// The result of one contact-force evaluation, shared by the reference and fast kernels so that
// compare/ can set them side by side.
#pragma once
#include <Eigen/Dense>
#include <cstddef>
#include <vector>

namespace jampack {

struct ContactForces {
  std::vector<double> force;   // x,y,z per particle
  std::vector<double> torque;  // x,y,z per particle
  std::vector<int> contacts;   // contact number per particle
  // Pair virial W_ab = sum_pairs (r_ij)_a (F_ij)_b (no symmetrisation; torques do not enter).
  Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();
  // Per-particle virial, only when asked for (9 per particle, row-major W_ab): each contact gives
  // half of r_ij F_ij^T to each of its two particles (LAMMPS compute stress/atom's pair part,
  // without its minus sign), so the sum over particles is `virial`. Units force x length.
  std::vector<double> particle_virial;
  std::size_t n_contacts = 0;
  // Largest overlap relative to the smaller radius, max delta / min(R_i, R_j) (wall contacts:
  // delta / R_i): the blow-up signal.
  double max_overlap_ratio = 0;
  // Flat-wall contacts (not in `contacts`, `n_contacts` or `virial`): their number and the total
  // force the walls exert on the particles (a bed at rest on a floor: minus its weight).
  std::size_t n_wall_contacts = 0;
  Eigen::Vector3d wall_force = Eigen::Vector3d::Zero();
};

}  // namespace jampack
