// The direct sum of S(q) for a few vectors, fast: the production spot check of `jampack sq`
// (compare::spot_check_sq) evaluates it on ~8 vectors of a 1e7-particle packing after the NUFFT.
//
//   S(q) = |F(q)|^2 / N,   F(q) = sum_j exp(-2 pi i (h s1_j + k s2_j + l s3_j))
//
// the definition of reference/structure_factor.hpp (its twin), evaluated differently: one pass
// over the points per block of 8 vectors, the points in fixed chunks (partial sums added in chunk
// order, so the result does not depend on the thread count), and sin/cos of the phase by the
// branch-free polynomial of fast/sincos_turns.hpp, so that the loop over points vectorises
// (timings against the reference: BENCHMARKS.md).
//
// Agreement with the reference: each term differs by a few 1e-16 (the phase is formed the same
// way; sin/cos are both within ~2 ulp of exact), and the two sums round differently, so F agrees
// to ~N * 1e-16 and S to ~2 sqrt(S/N) N 1e-16 + ... ; tests/test_compare_sq.cpp asserts
// |S_fast - S_ref| <= 1e-12 (1 + S) on the gate's configurations.
#pragma once
#include <cstddef>
#include <vector>

#include "core/qvectors.hpp"

namespace jampack::fast {

// S for the vectors set.hkl[i], i in `indices`, in that order.
std::vector<double> direct_structure_factor(const FractionalPoints& points, const QVectorSet& set,
                                            const std::vector<std::size_t>& indices);

}  // namespace jampack::fast
