// Luding's frame correction, shared by the reference pair and wall laws (the fast kernels keep
// their own copy: the twins stay independent so that the gate can catch a mistake in either).
#pragma once
#include <Eigen/Dense>
#include <cmath>

namespace jampack::reference {

// Removes the component of a spring along the current normal and restores its length: Luding,
// Granular Matter 10, 235 (2008), eq. 17, applied by LAMMPS when |spring . n| k > 1e-10 F_crit
// (dem-model.md §1.3 step 1, §1.4 step 1).
inline void rotate_into_tangent_plane(Eigen::Vector3d& spring, const Eigen::Vector3d& n, double k,
                                      double f_crit) {
  const double along = spring.dot(n);
  if (std::abs(along) * k > 1e-10 * f_crit) {
    const double length = spring.norm();
    spring -= along * n;
    const double projected = spring.norm();
    spring *= projected > 0 ? length / projected : 0.0;
  }
}

}  // namespace jampack::reference
