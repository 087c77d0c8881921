// The set of wavevectors on which S(q) is evaluated, and the fractional coordinates it acts on.
//
// 3D: q = h b1 + k b2 + l b3 on the reciprocal lattice of the box (core/box.hpp), 0 < |q| <= q_max.
// 2D: q = (qx, qy, 0) on the reciprocal lattice of the in-plane cell a = (lx,0), b = (xy,ly), for
//     the particles of a slab z0 <= z < z1 of an x-y periodic bed; z drops out of q.r.
// Because S(q) = S(-q) only the half space h > 0, or h = 0 and k > 0, or h = k = 0 and l > 0 is
// stored; each stored vector stands for itself and its negative.
// Folding by M keeps only the sub-lattice q = M (h,k,l) b; the fast kernel reaches it with a grid
// M times smaller by replacing s with (M s) mod 1.
#pragma once
#include <Eigen/Dense>
#include <array>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"

namespace jampack {

struct QVectorSet {
  int dims = 3;                         // 3, or 2 for q_z = 0 on the in-plane lattice
  int fold = 1;                         // vectors are fold * (reduced indices)
  double q_max = 0;                     // inverse length
  std::vector<std::array<int, 3>> hkl;  // Miller indices of each vector (already times fold)
  std::vector<Eigen::Vector3d> q;       // Cartesian wavevector
  std::vector<double> q_norm;           // |q|
  std::array<int, 3> max_reduced{0, 0, 0};  // max |index / fold| per axis over the set

  std::size_t size() const { return hkl.size(); }
};

// All half-space vectors with 0 < |q| <= q_max (times `fold`), sorted by |q| then (h,k,l).
// Throws InputError if q_max is not positive or fold < 1, and ResourceError, before anything is
// allocated, if the set would not fit in memory (half_space_vector_estimate).
QVectorSet half_space_vectors(const Box& box, double q_max, int dims = 3, int fold = 1);

// About how many vectors half_space_vectors returns: the reciprocal-lattice points in the
// half ball, (4/3) pi q_max^3 / (2 |det B|) in 3D and pi q_max^2 / (2 |det B_2|) in 2D, with
// det B the reciprocal cell's volume (area), times fold^-dims, plus a shell one cell thick for the
// points the volume misses at small q_max. A double: infinite or huge for an absurd q_max.
double half_space_vector_estimate(const Box& box, double q_max, int dims = 3, int fold = 1);
// Bytes of one stored vector at the peak of half_space_vectors (indices, q, |q|, the sort's
// copies) plus its S value.
inline constexpr double bytes_per_q_vector = 128;

// The vectors of `low` followed by those of `high` with |q| > low.q_max (a full-range set: every
// vector at low q, a folded sub-lattice above). The result has fold 1 and full Miller indices, so
// the direct sum can evaluate it; the fast method evaluates the two parts separately.
QVectorSet concatenate(const QVectorSet& low, const QVectorSet& high);
// Indices into `high` of the vectors concatenate() keeps.
std::vector<std::size_t> above(const QVectorSet& high, double q);

// Fractional coordinates s in [0,1) of the particles, `dims` values per particle, in the same
// frame as QVectorSet: 3D uses s = H^{-1}(r - origin); 2D the in-plane cell. For 2D only particles
// with slab_lo <= z < slab_hi are kept (all if slab_lo >= slab_hi).
struct FractionalPoints {
  int dims = 3;
  std::vector<double> s;  // dims values per point
  std::size_t size() const { return s.size() / static_cast<std::size_t>(dims); }
};
FractionalPoints fractional_points(const Box& box, const Particles& particles, int dims = 3,
                                   double slab_lo = 0, double slab_hi = 0);

// Reciprocal basis used for the set: columns b1 b2 (b3) of the 3D or in-plane lattice.
Eigen::Matrix3d reciprocal_basis(const Box& box, int dims);

}  // namespace jampack
