// The gate between the S(q) twins: run reference/ (direct sum) and fast/ (NUFFT) on the same points
// and vectors, and measure |S_fast - S_reference|.
//
// Tolerance: the fast method's --tol is an absolute bound per S value, so the gate asserts
// max_i |S_fast,i - S_ref,i| <= tol over every vector compared. The reference itself carries a
// rounding error of order N * 1e-16 in F, i.e. ~2 sqrt(S/N) * N * 1e-16 in S (1e-12 at N = 1e6),
// far below any tol the fast method accepts.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "fast/structure_factor.hpp"

namespace jampack::compare {

struct SqComparison {
  std::string name;
  std::size_t n_points = 0;
  std::size_t n_vectors = 0;      // vectors in the set
  std::size_t n_compared = 0;     // vectors with a reference value
  double tol = 0;
  double max_abs_error = 0;
  double rms_error = 0;
  double max_error_at_q = 0;      // |q| where the largest error sits
  double seconds_reference = 0;   // the direct sum on the compared vectors (spot check: fast/direct_sum)
  double seconds_fast = 0;        // for all vectors
  fast::SqReport report;
  bool passed() const { return max_abs_error <= tol; }
};

// Both kernels on all vectors, or on `subset` vectors (the largest-S quarter, then a fixed-seed
// random sample) when given, for systems where the direct sum over every vector is too slow.
SqComparison compare_sq(const std::string& name, const FractionalPoints& points,
                        const QVectorSet& set, const fast::SqOptions& options,
                        std::optional<std::size_t> subset = std::nullopt);

// Production spot check: given S already computed by the fast kernel, evaluate the direct sum on
// `count` vectors (the largest-S quarter, then fixed-seed random ones) and report the largest
// deviation. Cost O(count * N). The direct sum here is fast/direct_sum.hpp (the vectorised
// evaluation of the reference's definition, itself gated against the reference to 1e-12 (1 + S)
// by tests/test_compare_sq.cpp): 8 vectors of a 1e7 packing take ~0.17 s instead of ~2.5 s.
SqComparison spot_check_sq(const FractionalPoints& points, const QVectorSet& set,
                           const std::vector<double>& S_fast, double tol, std::size_t count);

// One line: name, N, vectors, max and rms error, tol, times, verdict.
std::string format_comparison(const SqComparison& c);

}  // namespace jampack::compare
