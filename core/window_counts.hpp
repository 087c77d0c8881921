// Coordination in spherical windows (the paper's coordination field; analysis-methods.md §4, §5):
//   n_i(R) = #{ j != i : |r_ij| < R },  r_ij the minimum image of x_i - x_j,  R = W sigma / 2,
//   c_i(W) = n_i / (phi W^3)  (phi W^3 is the uniform expectation: rho (pi/6) W^3 sigma^3 with
//   rho = 6 phi / (pi sigma^3) for spheres of diameter sigma).
// Counts are exact integers; the reference (reference/window_counts.hpp, all pairs) and the fast
// kernel (fast/window_counts.hpp, cell rows with bulk prefix sums) must give the same integers
// (compare/coord_compare.hpp), so both decide every pair they test with WindowSeparation below.
//
// Legal windows: R < min_k w_k / 2 (w_k the perpendicular widths V / |a_i x a_j|). Then no two
// images of a centre lie inside one window: any lattice vector H m (m != 0) has a component
// |m_k| w_k >= w_min along the normal of some face, so images are at least w_min apart. And the
// image inside (if any) has fractional coordinates in (-1/2, 1/2): its k-th one is its component
// along that normal divided by w_k, below R / w_k < 1/2. So reducing the fractional separation by
// rounding finds it, without the search over neighbouring images a general minimum image needs.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"

namespace jampack {

// The squared length of the separation x_i - x_j reduced by whole cell vectors to fractional
// coordinates in [-1/2, 1/2]: the only image that can lie inside a legal window. One expression,
// written out in a fixed order, compiled without FMA contraction wherever the window kernels use
// it (CMakeLists.txt: -ffp-contract=off), so that both kernels get the same bits.
class WindowSeparation {
 public:
  explicit WindowSeparation(const Box& box) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        H_[3 * r + c] = box.matrix()(r, c);
        Hinv_[3 * r + c] = box.inverse()(r, c);
      }
  }
  // |r|^2 of the image r = (x_i - x_j) - H m, m the integer shift (as doubles). The reference
  // takes m = nearbyint(H^-1 (x_i - x_j)), the image that can lie inside a legal window; the fast
  // kernel the shift of the image it is visiting: where that image is the one inside, the two
  // shifts are the same integers, and so the two distances the same bits.
  double squared(const double* xi, const double* xj, const double* m) const {
    return squared(H_, xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2], m[0], m[1], m[2]);
  }
  // The same expression on the differences d = x_i - x_j and the shift m given one by one (H in
  // row-major order, matrix()): for kernels that loop over j in structure-of-arrays form.
  static double squared(const double* H, double dx, double dy, double dz, double m0, double m1, double m2) {
    const double rx = dx - (H[0] * m0 + H[1] * m1 + H[2] * m2);
    const double ry = dy - (H[3] * m0 + H[4] * m1 + H[5] * m2);
    const double rz = dz - (H[6] * m0 + H[7] * m1 + H[8] * m2);
    return rx * rx + ry * ry + rz * rz;
  }
  // The same bits for an upper-triangular H (every Box: LAMMPS's restricted form), without the
  // products by the zeros below the diagonal: H_k * m is +-0 there, and adding +-0 to a sum
  // changes at most the sign of a zero sum, which changes at most the sign of a zero component
  // r_a = d_a - sum (when d_a is a zero), and not its square.
  static double squared_upper(const double* H, double dx, double dy, double dz, double m0, double m1, double m2) {
    const double rx = dx - (H[0] * m0 + H[1] * m1 + H[2] * m2);
    const double ry = dy - (H[4] * m1 + H[5] * m2);
    const double rz = dz - H[8] * m2;
    return rx * rx + ry * ry + rz * rz;
  }
  const double* matrix() const { return H_; }
  // matrix() for the kernels that use squared_upper; std::logic_error if H is not upper
  // triangular (every Box is).
  const double* upper_matrix() const {
    if (H_[3] != 0 || H_[6] != 0 || H_[7] != 0)
      throw std::logic_error("WindowSeparation: the cell matrix is not upper triangular");
    return H_;
  }
  double squared(const double* xi, const double* xj) const {
    const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
    const double m[3] = {std::nearbyint(Hinv_[0] * dx + Hinv_[1] * dy + Hinv_[2] * dz),
                         std::nearbyint(Hinv_[3] * dx + Hinv_[4] * dy + Hinv_[5] * dz),
                         std::nearbyint(Hinv_[6] * dx + Hinv_[7] * dy + Hinv_[8] * dz)};
    return squared(xi, xj, m);
  }

 private:
  double H_[9], Hinv_[9];
};

// Window radii R_k (length) and, per radius, the count of other centres inside each particle's
// window: count[k][i] for particle i of the input order (self excluded).
struct WindowCounts {
  std::vector<double> radius;
  std::vector<std::vector<std::uint32_t>> count;
};

// A box in which the window counts of a configuration periodic in x and y only (a bed on a wall,
// with a free surface or a second wall) are periodic counts: the same x-y cell, and along z a
// period longer than the centres' extent plus twice r_max (plus a margin), so that every periodic
// image of a centre is farther than r_max from every other centre. Counts in it are the counts
// with z open, and both kernels count in the same box (the same integers). InputError naming
// `where` if x or y is not periodic, or if z is open and the box is tilted in xz or yz (LAMMPS
// allows neither).
Box box_for_open_z(const Box& box, const std::array<bool, 3>& periodic, const Particles& particles, double r_max,
                   const std::string& where);

// Throws InputError naming `where` unless the box is periodic in all three directions and every
// radius is positive, finite and below half the smallest perpendicular width.
void check_window_radii(const Box& box, const std::array<bool, 3>& periodic,
                        const std::vector<double>& radii, const std::string& where);

}  // namespace jampack
