#include "compare/sq_checked.hpp"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>

#include "core/errors.hpp"

namespace jampack::compare {

CheckedSq checked_structure_factor(fast::SqOptions options, const SqEvaluator& evaluate,
                                   const SqChecker& check, int max_attempts) {
  CheckedSq out;
  for (int attempt = 0;; ++attempt) {
    out.report = fast::SqReport{};
    out.attempts = attempt + 1;
    out.s_bound_guess = options.s_bound_guess;
    out.S = evaluate(options, out.report);
    const auto t0 = std::chrono::steady_clock::now();
    out.check = check(out.S);
    out.seconds_check += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (out.check.passed()) return out;
    if (out.attempts >= max_attempts)
      throw NumericalError(fmt::format(
          "the fast S(q) missed its tolerance: max |dS| = {:.3g} > tol = {:.3g} on the spot-check "
          "vectors (at |q| = {:.6g}) after {} attempts; rerun with a smaller --tol or --method "
          "reference",
          out.check.max_abs_error, options.tol, out.check.max_error_at_q, out.attempts));
    const double r = 2 * out.check.max_abs_error / options.tol;
    options.s_bound_guess = std::max(out.report.s_bound, options.s_bound_guess) * std::max(4.0, r * r);
  }
}

}  // namespace jampack::compare
