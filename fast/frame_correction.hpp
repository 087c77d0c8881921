// Luding's frame correction for the fast wall kernel (the fast pair law, fast/contact_law.hpp, applies
// the same step as selects over a batch; reference/contact_law.hpp holds the twin's own copy).
#pragma once
#include <Eigen/Dense>
#include <cmath>

namespace jampack::fast {

// Drop the spring's component along n and restore its length, when |spring . n| k > 1e-10 F_crit
// (Luding, Granular Matter 10, 235 (2008), eq. 17; dem-model.md §1.3 step 1).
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

}  // namespace jampack::fast
