// Periodic triclinic box in the LAMMPS convention.
//
// Edge vectors a = (lx,0,0), b = (xy,ly,0), c = (xz,yz,lz) are the columns of the upper-triangular
// cell matrix H = [a b c]; the lower corner is `origin` = (xlo,ylo,zlo). A point is
//     r = origin + H s,   s = fractional coordinates, s in [0,1)^3 inside the cell.
// The reciprocal lattice vectors b_i are the columns of B = 2 pi H^{-T}, so b_i . a_j = 2 pi delta_ij
// and every wavevector compatible with the periodicity is q = h b1 + k b2 + l b3 (integer h,k,l),
// for which q.r = 2 pi (h s1 + k s2 + l s3) + const.
// Orthogonal boxes are the case xy = xz = yz = 0; there is no separate code path.
// Lengths are in the input's units; wavevectors in inverse input length.
#pragma once
#include <Eigen/Dense>
#include <array>
#include <string>

namespace jampack {

class Box {
 public:
  Box() = default;
  // From LAMMPS bounds (xlo xhi ylo yhi zlo zhi) and tilt factors. Throws InputError with `where`
  // in the message if an edge length is not positive or finite, or a tilt is not finite.
  static Box from_lammps(double xlo, double xhi, double ylo, double yhi, double zlo, double zhi,
                         double xy = 0, double xz = 0, double yz = 0,
                         const std::string& where = "box");
  // From an origin and a cell matrix whose columns are the edge vectors; the matrix must be
  // upper triangular with positive diagonal (LAMMPS restricted triclinic form).
  static Box from_matrix(const Eigen::Vector3d& origin, const Eigen::Matrix3d& H,
                         const std::string& where = "box");

  const Eigen::Vector3d& origin() const { return origin_; }
  const Eigen::Matrix3d& matrix() const { return H_; }       // columns a, b, c
  const Eigen::Matrix3d& inverse() const { return Hinv_; }   // H^{-1}
  double lx() const { return H_(0, 0); }
  double ly() const { return H_(1, 1); }
  double lz() const { return H_(2, 2); }
  double xy() const { return H_(0, 1); }
  double xz() const { return H_(0, 2); }
  double yz() const { return H_(1, 2); }
  double xlo() const { return origin_(0); }
  double ylo() const { return origin_(1); }
  double zlo() const { return origin_(2); }
  double xhi() const { return origin_(0) + lx(); }
  double yhi() const { return origin_(1) + ly(); }
  double zhi() const { return origin_(2) + lz(); }
  bool is_orthogonal() const { return xy() == 0 && xz() == 0 && yz() == 0; }
  double volume() const { return lx() * ly() * lz(); }
  // Largest edge length |a|, |b|, |c|.
  double max_edge() const;

  // Perpendicular widths w_i = V / |a_j x a_k|: the distance between opposite faces. A sphere of
  // radius r fits without touching its own periodic images iff r < min_i w_i / 2.
  Eigen::Vector3d perpendicular_widths() const;

  // Reciprocal lattice, columns b1 b2 b3: B = 2 pi H^{-T}.
  Eigen::Matrix3d reciprocal() const { return reciprocal_; }
  Eigen::Vector3d wavevector(int h, int k, int l) const {
    return reciprocal_ * Eigen::Vector3d(h, k, l);
  }

  // s = H^{-1}(r - origin) (not wrapped).
  Eigen::Vector3d to_fractional(const Eigen::Vector3d& r) const { return Hinv_ * (r - origin_); }
  // r = origin + H s.
  Eigen::Vector3d to_cartesian(const Eigen::Vector3d& s) const { return origin_ + H_ * s; }
  // The periodic image of r inside the cell, with s in [0,1)^3; `image` (if given) receives the
  // integer shifts n with r = wrapped + H n.
  Eigen::Vector3d wrap(const Eigen::Vector3d& r, Eigen::Vector3i* image = nullptr) const;
  // Shortest periodic image of a separation vector d: d + H n minimising |d + H n| over integer n.
  // Exact for every tilt: reduce s = H^{-1} d to [-1/2,1/2)^3 and search the 27 neighbouring
  // images (rounding alone is not the minimum image in a skewed cell).
  Eigen::Vector3d minimum_image(const Eigen::Vector3d& d) const;
  // The same over the in-plane images only, d + n_a a + n_b b (z not periodic: a bed between
  // walls). a and b lie in the x-y plane, so d_z is unchanged and only d_xy is reduced, in the
  // 2-D basis (a, b) with a 9-image search.
  Eigen::Vector3d minimum_image_xy(const Eigen::Vector3d& d) const;
  // minimum_image or minimum_image_xy.
  Eigen::Vector3d minimum_image(const Eigen::Vector3d& d, bool periodic_z) const {
    return periodic_z ? minimum_image(d) : minimum_image_xy(d);
  }

  // The LAMMPS rule for a legal tilt: |xy| <= lx/2, |xz| <= lx/2, |yz| <= ly/2 (with a tiny
  // tolerance). Returns an empty string if legal, else a sentence saying which factor is out.
  std::string tilt_problem() const;
  // The same periodic lattice with tilts within those limits: c -> c - m1 b, then c -> c - m2 a
  // and b -> b - m3 a, each m the nearest integer (the flips of LAMMPS fix deform). `change`
  // receives the integer matrix M with H = H_reduced M, so image flags n become M n and unwrapped
  // positions r + H n are unchanged. A legal box is returned as it is (M = I).
  Box reduced(Eigen::Matrix3i* change = nullptr) const;

  bool operator==(const Box& o) const { return origin_ == o.origin_ && H_ == o.H_; }

 private:
  void finish(const std::string& where);
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d Hinv_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d reciprocal_ = 2 * 3.14159265358979323846 * Eigen::Matrix3d::Identity();
};

}  // namespace jampack
