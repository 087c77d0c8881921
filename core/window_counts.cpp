#include "core/window_counts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"

namespace jampack {

Box box_for_open_z(const Box& box, const std::array<bool, 3>& periodic, const Particles& p, double r_max,
                   const std::string& where) {
  if (!periodic[0] || !periodic[1])
    throw InputError(fmt::format("{}: window counts need a box periodic in x and y (this one is '{}{}{}')", where,
                                 periodic[0] ? 'p' : 'f', periodic[1] ? 'p' : 'f', periodic[2] ? 'p' : 'f'));
  if (box.xz() != 0 || box.yz() != 0)
    throw InputError(fmt::format("{}: a box open in z with xz or yz tilt ({}, {}); LAMMPS allows tilt into z only "
                                 "with z periodic", where, box.xz(), box.yz()));
  if (p.size() == 0) return box;
  double lo = p.position[2], hi = p.position[2];
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo = std::min(lo, p.position[3 * i + 2]);
    hi = std::max(hi, p.position[3 * i + 2]);
  }
  if (!std::isfinite(lo) || !std::isfinite(hi))
    throw InputError(fmt::format("{}: a centre has a non-finite z", where));
  const double pad = r_max + 1e-6 * (1 + (hi - lo) + r_max);  // images at least extent + 2 r_max + margin apart
  Eigen::Matrix3d H = box.matrix();  // the x-y cell exactly as it is
  H(2, 2) = (hi + pad) - (lo - pad);
  const Eigen::Vector3d origin(box.origin()(0), box.origin()(1), lo - pad);
  return Box::from_matrix(origin, H, where);
}

void check_window_radii(const Box& box, const std::array<bool, 3>& periodic,
                        const std::vector<double>& radii, const std::string& where) {
  if (!(periodic[0] && periodic[1] && periodic[2]))
    throw InputError(fmt::format("{}: window counts need a box periodic in x, y and z (this one is "
                                 "'{}{}{}'); jampack coord also counts a bed periodic in x and y only",
                                 where, periodic[0] ? 'p' : 'f', periodic[1] ? 'p' : 'f', periodic[2] ? 'p' : 'f'));
  if (radii.empty()) throw InputError(fmt::format("{}: no window given", where));
  const Eigen::Vector3d w = box.perpendicular_widths();
  const double w_min = w.minCoeff();
  for (double R : radii) {
    if (!(R > 0) || !std::isfinite(R))
      throw InputError(fmt::format("{}: window radius {} must be positive and finite", where, R));
    if (!(R < 0.5 * w_min * (1 - 1e-9)))  // strictly below, beyond rounding
      throw InputError(fmt::format(
          "{}: a window of radius {} (diameter {}) reaches half the smallest perpendicular width of "
          "the box, {} / 2 = {} (widths {} {} {}): it would meet a centre's own periodic image; use "
          "a smaller W or a larger packing (replicate it: make_sq_input replicate)",
          where, R, 2 * R, w_min, 0.5 * w_min, w(0), w(1), w(2)));
  }
}

}  // namespace jampack
