#include "fast/rdf.hpp"

#include <omp.h>

#include <cmath>

#include "core/window_counts.hpp"
#include "fast/cell_grid.hpp"

namespace jampack::fast {

PairHistogram pair_histogram(const Box& box, const Particles& p, double dr, std::size_t n_bins, int threads) {
  if (threads <= 0) threads = omp_get_max_threads();
  PairHistogram h;
  h.dr = dr;
  h.pairs.assign(n_bins, 0);
  const std::size_t n = p.size();
  if (n < 2 || n_bins == 0) return h;
  const double r_max = static_cast<double>(n_bins) * dr, r_max2 = r_max * r_max;
  const CellGrid g = make_cell_grid(box, p, r_max, threads);
  const long n0 = g.nc[0], n1 = g.nc[1], n2 = g.nc[2];
  const WindowSeparation separation(box);
  std::vector<std::uint64_t> ordered(n_bins, 0);
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::uint64_t> local(n_bins, 0);
#pragma omp for schedule(dynamic, 64)
    for (long b = 0; b < static_cast<long>(n); ++b) {
      const double* xi = &g.x[3 * b];
      const double* wi = &g.wrap[3 * b];
      long k[3];
      for (int a = 0; a < 3; ++a)
        k[a] = std::min(g.nc[a] - 1, static_cast<long>(g.u[3 * b + a] * static_cast<double>(g.nc[a])));
      for (long d2 = -1; d2 <= 1; ++d2) {
        long M2 = 0;
        const long c2 = wrap_index(k[2] + d2, n2, M2);
        for (long d1 = -1; d1 <= 1; ++d1) {
          long M1 = 0;
          const long c1 = wrap_index(k[1] + d1, n1, M1);
          for (long d0 = -1; d0 <= 1; ++d0) {
            long M0 = 0;
            const long c0 = wrap_index(k[0] + d0, n0, M0);
            const std::size_t c = static_cast<std::size_t>(c0 + n0 * (c1 + n1 * c2));
            // m = w_i + (the periods of the visited cell) - w_j.
            const double t0 = wi[0] + static_cast<double>(M0), t1 = wi[1] + static_cast<double>(M1),
                         t2 = wi[2] + static_cast<double>(M2);
            for (std::size_t j = g.start[c]; j < g.start[c + 1]; ++j) {
              if (j == static_cast<std::size_t>(b) && M0 == 0 && M1 == 0 && M2 == 0) continue;
              const double m[3] = {t0 - g.wrap[3 * j], t1 - g.wrap[3 * j + 1], t2 - g.wrap[3 * j + 2]};
              const double r2 = separation.squared(xi, &g.x[3 * j], m);
              if (!(r2 < r_max2)) continue;
              const auto bin = static_cast<std::size_t>(std::sqrt(r2) / dr);
              if (bin < n_bins) ++local[bin];
            }
          }
        }
      }
    }
#pragma omp critical
    for (std::size_t q = 0; q < n_bins; ++q) ordered[q] += local[q];
  }
  for (std::size_t q = 0; q < n_bins; ++q) h.pairs[q] = ordered[q] / 2;
  return h;
}

}  // namespace jampack::fast
