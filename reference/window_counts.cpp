#include "reference/window_counts.hpp"

#include <omp.h>

namespace jampack::reference {

WindowCounts window_counts_of(const Box& box, const Particles& p, const std::vector<double>& radii,
                              const std::vector<std::size_t>& queries, int threads) {
  const WindowSeparation separation(box);
  std::vector<double> R2;
  for (double R : radii) R2.push_back(R * R);
  WindowCounts out;
  out.radius = radii;
  out.count.assign(radii.size(), std::vector<std::uint32_t>(queries.size(), 0));
  const long n = static_cast<long>(p.size()), q_count = static_cast<long>(queries.size());
  const double* x = p.position.data();
#pragma omp parallel for num_threads(threads > 0 ? threads : omp_get_max_threads()) schedule(dynamic, 16)
  for (long q = 0; q < q_count; ++q) {
    const long i = static_cast<long>(queries[q]);
    std::vector<std::uint32_t> c(R2.size(), 0);
    for (long j = 0; j < n; ++j) {
      if (j == i) continue;
      const double r2 = separation.squared(x + 3 * i, x + 3 * j);
      for (std::size_t k = 0; k < R2.size(); ++k) c[k] += r2 < R2[k];
    }
    for (std::size_t k = 0; k < R2.size(); ++k) out.count[k][q] = c[k];
  }
  return out;
}

WindowCounts window_counts(const Box& box, const Particles& p, const std::vector<double>& radii,
                           int threads) {
  std::vector<std::size_t> all(p.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  return window_counts_of(box, p, radii, all, threads);
}

}  // namespace jampack::reference
