#include "compare/sq_compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <random>

#include "fast/direct_sum.hpp"
#include "reference/structure_factor.hpp"

namespace jampack::compare {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<std::size_t> sample_vectors(const std::vector<double>& S, std::size_t count) {
  const std::size_t m = S.size();
  std::vector<std::size_t> idx;
  if (count >= m) {
    idx.resize(m);
    std::iota(idx.begin(), idx.end(), 0);
    return idx;
  }
  // The largest quarter of `count` by S first: aliasing errors concentrate where the images are
  // coherent, i.e. on the strongest peaks (Bragg peaks, the coarse lattice of a replica).
  std::vector<std::size_t> by_s(m);
  std::iota(by_s.begin(), by_s.end(), 0);
  const std::size_t top = std::max<std::size_t>(1, count / 4);
  std::partial_sort(by_s.begin(), by_s.begin() + top, by_s.end(),
                    [&](std::size_t a, std::size_t b) { return S[a] > S[b] || (S[a] == S[b] && a < b); });
  idx.assign(by_s.begin(), by_s.begin() + top);
  std::mt19937_64 rng(20261214);
  std::uniform_int_distribution<std::size_t> pick(0, m - 1);
  while (idx.size() < count) {
    const std::size_t i = pick(rng);
    if (std::find(idx.begin(), idx.end(), i) == idx.end()) idx.push_back(i);
  }
  return idx;
}

void fill_errors(SqComparison& c, const QVectorSet& set, const std::vector<double>& S_fast,
                 const std::vector<std::size_t>& idx, const std::vector<double>& S_ref) {
  double sum2 = 0;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const double e = std::abs(S_fast[idx[i]] - S_ref[i]);
    sum2 += e * e;
    if (e > c.max_abs_error || !std::isfinite(e)) {
      c.max_abs_error = std::isfinite(e) ? e : INFINITY;
      c.max_error_at_q = set.q_norm[idx[i]];
    }
  }
  c.n_compared = idx.size();
  c.rms_error = idx.empty() ? 0 : std::sqrt(sum2 / idx.size());
}

}  // namespace

SqComparison compare_sq(const std::string& name, const FractionalPoints& points,
                        const QVectorSet& set, const fast::SqOptions& options,
                        std::optional<std::size_t> subset) {
  SqComparison c;
  c.name = name;
  c.n_points = points.size();
  c.n_vectors = set.size();
  c.tol = options.tol;
  auto t0 = Clock::now();
  const std::vector<double> S_fast = fast::structure_factor(points, set, options, &c.report);
  c.seconds_fast = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::vector<std::size_t> idx = sample_vectors(S_fast, subset.value_or(set.size()));
  t0 = Clock::now();
  const std::vector<double> S_ref = reference::structure_factor(points, set, idx);
  c.seconds_reference = std::chrono::duration<double>(Clock::now() - t0).count();
  fill_errors(c, set, S_fast, idx, S_ref);
  return c;
}

SqComparison spot_check_sq(const FractionalPoints& points, const QVectorSet& set,
                           const std::vector<double>& S_fast, double tol, std::size_t count) {
  SqComparison c;
  c.name = "spot check";
  c.n_points = points.size();
  c.n_vectors = set.size();
  c.tol = tol;
  const std::vector<std::size_t> idx = sample_vectors(S_fast, count);
  const auto t0 = Clock::now();
  const std::vector<double> S_ref = fast::direct_structure_factor(points, set, idx);
  c.seconds_reference = std::chrono::duration<double>(Clock::now() - t0).count();
  fill_errors(c, set, S_fast, idx, S_ref);
  return c;
}

std::string format_comparison(const SqComparison& c) {
  return fmt::format(
      "{:<28} N={:<8} vectors={:<8} compared={:<8} max|dS|={:<10.3g} rms={:<10.3g} tol={:<8.1e} "
      "w={:<2} t_fast={:.3f}s t_ref={:.3f}s  {}",
      c.name, c.n_points, c.n_vectors, c.n_compared, c.max_abs_error, c.rms_error, c.tol,
      c.report.kernel.width, c.seconds_fast, c.seconds_reference, c.passed() ? "PASS" : "FAIL");
}

}  // namespace jampack::compare
