#include "core/window_counts.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"

namespace jampack {

void check_window_radii(const Box& box, const std::array<bool, 3>& periodic,
                        const std::vector<double>& radii, const std::string& where) {
  if (!(periodic[0] && periodic[1] && periodic[2]))
    throw InputError(fmt::format("{}: window counts need a box periodic in x, y and z (this one is "
                                 "'{}{}{}'); a bed between walls is not supported yet",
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
