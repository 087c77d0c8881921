// The box as LAMMPS files state it: bounds xlo xhi ylo yhi zlo zhi and tilts xy xz yz
// (LAMMPS doc, Howto_triclinic). jampack's Box keeps the origin and the edge lengths, and readers
// (Box::from_lammps, like LAMMPS) compute lx = xhi - xlo in double arithmetic, so writing the
// rounded xhi = xlo + lx can read back an lx one ulp off. The writers therefore choose, among the
// doubles within a few ulps of the exact bound, one that reads back to the same Box bit for bit.
// Such a double exists when the bound's binary exponent is not larger than that of the number it
// encodes (for example xlo <= 0 < xhi), and always for a box that was read from a LAMMPS file of
// the same kind: the bound in that file is one. Otherwise the box reads back within one ulp of
// the largest of bound, stated bound and edge length (tests/test_io.cpp checks both).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "core/box.hpp"

namespace jampack::io {

// The doubles b within four ulps of base + offset for which (b - offset) == base in double
// arithmetic, nearest first.
inline std::vector<double> sums_that_read_back(double base, double offset) {
  std::vector<double> found;
  const double sum = base + offset;
  if (sum - offset == base) found.push_back(sum);
  double below = sum, above = sum;
  for (int k = 0; k < 4; ++k) {
    below = std::nextafter(below, -std::numeric_limits<double>::infinity());
    above = std::nextafter(above, std::numeric_limits<double>::infinity());
    if (below - offset == base) found.push_back(below);
    if (above - offset == base) found.push_back(above);
  }
  return found;
}

// The nearest of those, or the rounded sum if there is none.
inline double sum_that_reads_back(double base, double offset) {
  const std::vector<double> found = sums_that_read_back(base, offset);
  return found.empty() ? base + offset : found.front();
}

// {xlo, xhi, ylo, yhi, zlo, zhi} of a box, as in a data file or an orthogonal dump.
inline std::array<double, 6> lammps_bounds(const Box& box) {
  return {box.xlo(), sum_that_reads_back(box.lx(), box.xlo()),
          box.ylo(), sum_that_reads_back(box.ly(), box.ylo()),
          box.zlo(), sum_that_reads_back(box.lz(), box.zlo())};
}

// A triclinic dump states the bounding box of the tilted cell instead (LAMMPS doc, dump command
// and Howto_triclinic):
//   xlo_bound = xlo + min(0, xy, xz, xy+xz)   xhi_bound = xhi + max(0, xy, xz, xy+xz)
//   ylo_bound = ylo + min(0, yz)              yhi_bound = yhi + max(0, yz)
//   zlo_bound = zlo                           zhi_bound = zhi
struct BoundingShift {
  double xlo, xhi, ylo, yhi;
};
inline BoundingShift bounding_shift(double xy, double xz, double yz) {
  return {std::min({0.0, xy, xz, xy + xz}), std::max({0.0, xy, xz, xy + xz}), std::min(0.0, yz),
          std::max(0.0, yz)};
}

// Bounding bounds {xlo_bound, xhi_bound, ylo_bound, yhi_bound, zlo_bound, zhi_bound} of a box.
// A hi bound reads back through two roundings (hi = hi_bound - shift, then l = hi - lo), so the
// search runs over the hi values that give l and, for each, the bounding values that give hi.
inline std::array<double, 6> dump_bounding_bounds(const Box& box) {
  const BoundingShift s = bounding_shift(box.xy(), box.xz(), box.yz());
  const auto hi_bound = [](double lo, double length, double shift) {
    for (double hi : sums_that_read_back(length, lo)) {
      const std::vector<double> bound = sums_that_read_back(hi, shift);
      if (!bound.empty()) return bound.front();
    }
    return sum_that_reads_back(sum_that_reads_back(length, lo), shift);
  };
  return {sum_that_reads_back(box.xlo(), s.xlo),
          hi_bound(box.xlo(), box.lx(), s.xhi),
          sum_that_reads_back(box.ylo(), s.ylo),
          hi_bound(box.ylo(), box.ly(), s.yhi),
          box.zlo(),
          sum_that_reads_back(box.lz(), box.zlo())};
}

// The inverse: {xlo, xhi, ylo, yhi, zlo, zhi} from a triclinic dump's bounding bounds.
inline std::array<double, 6> bounds_from_bounding(const std::array<double, 6>& bound, double xy,
                                                  double xz, double yz) {
  const BoundingShift s = bounding_shift(xy, xz, yz);
  return {bound[0] - s.xlo, bound[1] - s.xhi, bound[2] - s.ylo,
          bound[3] - s.yhi, bound[4],         bound[5]};
}

}  // namespace jampack::io
