// The production path of `jampack sq`: the fast S(q), then the gate on a few vectors (the direct
// sum, compare::spot_check_sq). If the gate finds an error above tol, the image bound S_b the plan
// assumed was too small (coherent images it could not see, e.g. a many-fold replicated packing,
// whose far images carry |F|^2/N ~ copies); the error scales as 1/sqrt(S_b), so S_b grows by
// max(4, (2 err/tol)^2) and the plan repeats, at most twice. A third miss throws NumericalError.
#pragma once
#include <functional>
#include <vector>

#include "compare/sq_compare.hpp"
#include "fast/structure_factor.hpp"

namespace jampack::compare {

// Computes S with the given options (the fast kernel over one or more vector sets).
using SqEvaluator = std::function<std::vector<double>(const fast::SqOptions&, fast::SqReport&)>;
// Compares S with the direct sum on some vectors.
using SqChecker = std::function<SqComparison(const std::vector<double>& S)>;

struct CheckedSq {
  std::vector<double> S;
  fast::SqReport report;    // of the last attempt
  SqComparison check;       // of the last attempt
  int attempts = 0;
  double s_bound_guess = 0; // the image bound the last attempt started from
  double seconds_check = 0;
};

// options.tol is the bound every S must meet; options.s_bound_guess the first attempt's S_b.
CheckedSq checked_structure_factor(fast::SqOptions options, const SqEvaluator& evaluate,
                                   const SqChecker& check, int max_attempts = 3);

}  // namespace jampack::compare
