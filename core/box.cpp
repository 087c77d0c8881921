#include "core/box.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "core/errors.hpp"

namespace jampack {

Box Box::from_lammps(double xlo, double xhi, double ylo, double yhi, double zlo, double zhi,
                     double xy, double xz, double yz, const std::string& where) {
  const double v[] = {xlo, xhi, ylo, yhi, zlo, zhi, xy, xz, yz};
  const char* names[] = {"xlo", "xhi", "ylo", "yhi", "zlo", "zhi", "xy", "xz", "yz"};
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(v[i]))
      throw InputError(fmt::format("{}: box value {} = {} is not a finite number", where,
                                   names[i], v[i]));
  Eigen::Matrix3d H;
  H << xhi - xlo, xy, xz, 0, yhi - ylo, yz, 0, 0, zhi - zlo;
  return from_matrix(Eigen::Vector3d(xlo, ylo, zlo), H, where);
}

Box Box::from_matrix(const Eigen::Vector3d& origin, const Eigen::Matrix3d& H,
                     const std::string& where) {
  Box b;
  b.origin_ = origin;
  b.H_ = H;
  b.finish(where);
  return b;
}

void Box::finish(const std::string& where) {
  if (!origin_.allFinite() || !H_.allFinite())
    throw InputError(fmt::format("{}: box has a non-finite origin or edge", where));
  if (H_(1, 0) != 0 || H_(2, 0) != 0 || H_(2, 1) != 0)
    throw InputError(fmt::format(
        "{}: box matrix must be upper triangular (a along x, b in the x-y plane), as in LAMMPS",
        where));
  const char* axis[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    if (!(H_(i, i) > 0))
      throw InputError(fmt::format("{}: box length l{} = {} must be positive (hi > lo)", where,
                                   axis[i], H_(i, i)));
  Hinv_ = H_.inverse();
  reciprocal_ = 2 * std::numbers::pi * Hinv_.transpose();
}

double Box::max_edge() const {
  return std::max({H_.col(0).norm(), H_.col(1).norm(), H_.col(2).norm()});
}

Eigen::Vector3d Box::perpendicular_widths() const {
  const Eigen::Vector3d a = H_.col(0), b = H_.col(1), c = H_.col(2);
  const double V = volume();
  return {V / b.cross(c).norm(), V / c.cross(a).norm(), V / a.cross(b).norm()};
}

Eigen::Vector3d Box::wrap(const Eigen::Vector3d& r, Eigen::Vector3i* image) const {
  Eigen::Vector3d s = to_fractional(r);
  Eigen::Vector3i n;
  for (int i = 0; i < 3; ++i) {
    n(i) = static_cast<int>(std::floor(s(i)));
    s(i) -= n(i);
    if (s(i) >= 1.0) {  // floor of a value just below an integer can round s up to exactly 1
      s(i) -= 1.0;
      n(i) += 1;
    }
  }
  if (image) *image = n;
  return to_cartesian(s);
}

Eigen::Vector3d Box::minimum_image(const Eigen::Vector3d& d) const {
  Eigen::Vector3d s = Hinv_ * d;
  for (int i = 0; i < 3; ++i) s(i) -= std::round(s(i));
  const Eigen::Vector3d d0 = H_ * s;
  Eigen::Vector3d best = d0;
  double best2 = d0.squaredNorm();
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const Eigen::Vector3d t = d0 + H_ * Eigen::Vector3d(i, j, k);
        const double t2 = t.squaredNorm();
        if (t2 < best2) {
          best2 = t2;
          best = t;
        }
      }
  return best;
}

Eigen::Vector3d Box::minimum_image_xy(const Eigen::Vector3d& d) const {
  // d_xy = t_a a + t_b b with a = (lx, 0), b = (xy, ly): t_b = d_y / ly, t_a = (d_x - xy t_b) / lx.
  double tb = d(1) / ly();
  double ta = (d(0) - xy() * tb) / lx();
  ta -= std::round(ta);
  tb -= std::round(tb);
  const Eigen::Vector3d d0(lx() * ta + xy() * tb, ly() * tb, d(2));
  Eigen::Vector3d best = d0;
  double best2 = d0.squaredNorm();
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) {
      if (i == 0 && j == 0) continue;
      const Eigen::Vector3d t = d0 + Eigen::Vector3d(lx() * i + xy() * j, ly() * j, 0.0);
      const double t2 = t.squaredNorm();
      if (t2 < best2) {
        best2 = t2;
        best = t;
      }
    }
  return best;
}

std::string Box::tilt_problem() const {
  const double eps = 1e-12;
  if (std::abs(xy()) > 0.5 * lx() * (1 + eps))
    return fmt::format("tilt xy = {} exceeds lx/2 = {}", xy(), 0.5 * lx());
  if (std::abs(xz()) > 0.5 * lx() * (1 + eps))
    return fmt::format("tilt xz = {} exceeds lx/2 = {}", xz(), 0.5 * lx());
  if (std::abs(yz()) > 0.5 * ly() * (1 + eps))
    return fmt::format("tilt yz = {} exceeds ly/2 = {}", yz(), 0.5 * ly());
  return {};
}

Box Box::reduced(Eigen::Matrix3i* change) const {
  Eigen::Matrix3i M = Eigen::Matrix3i::Identity();
  Box out = *this;
  if (tilt_problem().empty()) {
    if (change) *change = M;
    return out;
  }
  double xy_ = xy(), xz_ = xz(), yz_ = yz();
  const long m1 = std::lround(yz_ / ly());  // c -> c - m1 b
  yz_ -= m1 * ly();
  xz_ -= m1 * xy_;
  const long m2 = std::lround(xz_ / lx());  // c -> c - m2 a
  xz_ -= m2 * lx();
  const long m3 = std::lround(xy_ / lx());  // b -> b - m3 a
  xy_ -= m3 * lx();
  // b = b' + m3 a; c = c' + m1 b + m2 a = c' + m1 b' + (m2 + m1 m3) a.
  M(0, 1) = static_cast<int>(m3);
  M(0, 2) = static_cast<int>(m2 + m1 * m3);
  M(1, 2) = static_cast<int>(m1);
  if (change) *change = M;
  Eigen::Matrix3d H = H_;
  H(0, 1) = xy_;
  H(0, 2) = xz_;
  H(1, 2) = yz_;
  return from_matrix(origin_, H, "reduced box");
}

}  // namespace jampack
