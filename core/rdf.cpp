#include "core/rdf.hpp"

#include <numbers>

namespace jampack {

std::vector<double> radial_distribution(const PairHistogram& h, std::size_t n, const Box& box) {
  std::vector<double> g(h.pairs.size(), 0.0);
  const double pairs = 0.5 * static_cast<double>(n) * static_cast<double>(n - 1);
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double a = static_cast<double>(k), b = a + 1;
    const double shell = 4.0 / 3.0 * std::numbers::pi * (b * b * b - a * a * a) * h.dr * h.dr * h.dr;
    g[k] = static_cast<double>(h.pairs[k]) / (pairs * shell / box.volume());
  }
  return g;
}

}  // namespace jampack
