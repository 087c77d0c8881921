#include "reference/structure_factor.hpp"

#include "core/errors.hpp"

#include <cmath>
#include <numbers>
#include <numeric>

namespace jampack::reference {
namespace {

// S(h,k,l) = |sum_j exp(-2 pi i t_j)|^2 / N with t_j = h s1 + k s2 + l s3 (turns).
double direct_sum(const FractionalPoints& points, const std::array<int, 3>& hkl) {
  const std::size_t n = points.size();
  const int d = points.dims;
  double re = 0, im = 0;
  for (std::size_t j = 0; j < n; ++j) {
    double t = 0;
    for (int a = 0; a < d; ++a) t += hkl[a] * points.s[d * j + a];
    t -= std::round(t);  // exp(-2 pi i t) has period 1 in t
    const double phase = 2 * std::numbers::pi * t;
    re += std::cos(phase);
    im -= std::sin(phase);
  }
  return n ? (re * re + im * im) / static_cast<double>(n) : 0.0;
}

}  // namespace

std::vector<double> structure_factor(const FractionalPoints& points, const QVectorSet& set) {
  std::vector<std::size_t> all(set.size());
  std::iota(all.begin(), all.end(), 0);
  return structure_factor(points, set, all);
}

std::vector<double> structure_factor(const FractionalPoints& points, const QVectorSet& set,
                                     const std::vector<std::size_t>& indices) {
  if (points.size() == 0)
    throw InputError("S(q) of no particles is not defined (|sum|^2 / N with N = 0)");
  std::vector<double> S(indices.size());
  const long m = static_cast<long>(indices.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (long i = 0; i < m; ++i) S[i] = direct_sum(points, set.hkl[indices[i]]);
  return S;
}

}  // namespace jampack::reference
