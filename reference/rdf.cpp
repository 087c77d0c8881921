#include "reference/rdf.hpp"

#include <omp.h>

#include <cmath>

#include "core/window_counts.hpp"

namespace jampack::reference {

PairHistogram pair_histogram(const Box& box, const Particles& p, double dr, std::size_t n_bins, int threads) {
  const WindowSeparation separation(box);
  PairHistogram h;
  h.dr = dr;
  h.pairs.assign(n_bins, 0);
  const double r_max = static_cast<double>(n_bins) * dr, r_max2 = r_max * r_max;
  const long n = static_cast<long>(p.size());
  const double* x = p.position.data();
#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_max_threads())
  {
    std::vector<std::uint64_t> local(n_bins, 0);
#pragma omp for schedule(dynamic, 16)
    for (long i = 0; i < n; ++i)
      for (long j = i + 1; j < n; ++j) {
        const double r2 = separation.squared(x + 3 * i, x + 3 * j);
        if (!(r2 < r_max2)) continue;
        const auto k = static_cast<std::size_t>(std::sqrt(r2) / dr);
        if (k < n_bins) ++local[k];
      }
#pragma omp critical
    for (std::size_t k = 0; k < n_bins; ++k) h.pairs[k] += local[k];
  }
  return h;
}

}  // namespace jampack::reference
