// Reference static structure factor: the direct sum, written to be read against the definition.
//
//   S(q) = |F(q)|^2 / N,   F(q) = sum_j exp(-i q . r_j) = sum_j exp(-2 pi i (h s1_j + k s2_j + l s3_j))
//
// for q = h b1 + k b2 + l b3 on the box's reciprocal lattice, with s_j the fractional coordinates
// (core/qvectors.hpp). The phase is formed from the integer indices and fractional coordinates in
// double precision and reduced to [-1/2, 1/2) turns before sin/cos, so it is accurate to about
// 1e-16 * max|h s| turns whatever the box size. Cost O(N * n_vectors).
//
// Twin: fast/structure_factor.hpp (type-1 NUFFT). Gate: compare/sq_compare.hpp, which asserts
// |S_fast - S_reference| <= tol for every vector.
#pragma once
#include <cstddef>
#include <vector>

#include "core/qvectors.hpp"

namespace jampack::reference {

// S for every vector of `set`. Parallel over vectors only (each output is one independent sum, so
// the result does not depend on the thread count).
std::vector<double> structure_factor(const FractionalPoints& points, const QVectorSet& set);

// S for the vectors set.hkl[i], i in `indices` only (for spot checks of large systems).
std::vector<double> structure_factor(const FractionalPoints& points, const QVectorSet& set,
                                     const std::vector<std::size_t>& indices);

}  // namespace jampack::reference
