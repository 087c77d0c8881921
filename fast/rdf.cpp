#include "fast/rdf.hpp"

#include <omp.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/memory.hpp"
#include "core/window_counts.hpp"
#include "fast/cell_grid.hpp"

namespace jampack::fast {
namespace {

// Cells of edge >= r_max / kCellsPerRange in every perpendicular width.
constexpr double kCellsPerRange = 3;
// Pairs not in range go to one of these spare slots after the bins (spread over several, so that
// the increments of consecutive out-of-range pairs do not wait for each other).
constexpr std::size_t kSpareSlots = 8;
// Candidates binned at a time (the per-thread buffer of bin indices).
constexpr std::size_t kChunk = 512;

// The sorted particles in structure-of-arrays form (GridColumns) and their wrapped fractional
// positions u in [0, 1).
struct Columns : GridColumns {
  std::vector<double> u0, u1, u2;
};

// Bins of the pairs (i, j), j in [j0, j1), at the image shift t - w_j (t = w_i + M, the periods of
// the visited cell), into `bin` (an out-of-range pair into a spare slot after the bins): the
// distance by WindowSeparation's expression, the bin floor(sqrt(r^2) / dr) as the reference takes it.
inline void bin_pairs(const Columns& c, const double* H, std::size_t i, const double t[3], std::size_t j0,
                      std::size_t j1, double r_max2, double dr, std::size_t n_bins, std::uint32_t* bin) {
  const double xi = c.x[i], yi = c.y[i], zi = c.z[i], t0 = t[0], t1 = t[1], t2 = t[2];
  const double last = static_cast<double>(n_bins);
  const std::size_t n = j1 - j0;
  const double *x = c.x.data() + j0, *y = c.y.data() + j0, *z = c.z.data() + j0;
  const double *wx = c.wx.data() + j0, *wy = c.wy.data() + j0, *wz = c.wz.data() + j0;
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const double r2 = WindowSeparation::squared_upper(H, xi - x[k], yi - y[k], zi - z[k], t0 - wx[k], t1 - wy[k], t2 - wz[k]);
    const double q = std::min(std::sqrt(r2) / dr, last);
    bin[k] = r2 < r_max2 ? static_cast<std::uint32_t>(q) : static_cast<std::uint32_t>(n_bins + (k % kSpareSlots));
  }
}

// Adds the pairs (i, j), j in [j0, j1), to `histogram` (bins, then the spare slots).
inline void count_pairs(const Columns& c, const double* H, std::size_t i, const double t[3], std::size_t j0,
                        std::size_t j1, double r_max2, double dr, std::size_t n_bins, std::uint32_t* buffer,
                        std::uint64_t* histogram) {
  for (std::size_t a = j0; a < j1; a += kChunk) {
    const std::size_t b = std::min(j1, a + kChunk);
    bin_pairs(c, H, i, t, a, b, r_max2, dr, n_bins, buffer);
    for (std::size_t k = 0; k < b - a; ++k) ++histogram[buffer[k]];
  }
}

// The gap between a fractional coordinate u and the cell interval [K/n, (K+1)/n) (0 inside).
inline double gap(double u, long K, long n) {
  const double lo = static_cast<double>(K) / static_cast<double>(n), hi = static_cast<double>(K + 1) / static_cast<double>(n);
  return std::max({0.0, lo - u, u - hi});
}

}  // namespace

// The particles are visited cell by cell; particle i meets, row by row of cells along a (rows
// (d1, d2) with d2 > 0, or d2 = 0 and d1 > 0; and the cells after its own in its own row; and the
// particles after it in its own cell: each unordered pair of cells once), the run of cells of the
// row that can hold a point within r_max of it. A row's cells are consecutive sorted particles, so
// the run is one range (or two or three where it crosses the periodic boundary, each at its own
// image). Lower bounds on the distance to a cell decide what is visited, conservatively: along
// each face normal, the fractional gap g_a times the width w_a; overall, s_min |g| with s_min the
// smallest singular value of the cell matrix.
PairHistogram pair_histogram(const Box& box, const Particles& p, double dr, std::size_t n_bins, int threads) {
  if (threads <= 0) threads = omp_get_max_threads();
  PairHistogram h;
  h.dr = dr;
  h.pairs.assign(n_bins, 0);
  const std::size_t n = p.size();
  if (n < 2 || n_bins == 0) return h;
  const double r_max = static_cast<double>(n_bins) * dr, r_max2 = r_max * r_max;
  Columns c;
  long nc[3];
  std::vector<std::size_t> start;
  {
    const CellGrid g = make_cell_grid(box, p, r_max / kCellsPerRange, threads);
    for (int a = 0; a < 3; ++a) nc[a] = g.nc[a];
    start = g.start;
    static_cast<GridColumns&>(c) = grid_columns(g);
    for (auto* v : {&c.u0, &c.u1, &c.u2}) resize_large(*v, n);
    for (std::size_t b = 0; b < n; ++b) {
      c.u0[b] = g.u[3 * b];
      c.u1[b] = g.u[3 * b + 1];
      c.u2[b] = g.u[3 * b + 2];
    }
  }
  const Eigen::Vector3d w = box.perpendicular_widths();
  const Eigen::Matrix3d HtH = box.matrix().transpose() * box.matrix();
  const double s_min = std::sqrt(std::max(
      0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(HtH, Eigen::EigenvaluesOnly).eigenvalues().minCoeff()));
  const double limit = r_max * (1 + 1e-9);  // conservative: a cell at the limit is visited
  long reach[3];
  for (int a = 0; a < 3; ++a) reach[a] = std::min(nc[a], static_cast<long>(r_max / (w(a) / nc[a])) + 1);
  const WindowSeparation separation(box);
  const double* H = separation.upper_matrix();
  const long cells = nc[0] * nc[1] * nc[2];
  std::vector<std::uint64_t> total(n_bins, 0);
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::uint64_t> local(n_bins + kSpareSlots, 0);
    std::vector<std::uint32_t> buffer(kChunk);
#pragma omp for schedule(dynamic, 16)
    for (long cell = 0; cell < cells; ++cell) {
      const long k0 = cell % nc[0], k1 = (cell / nc[0]) % nc[1], k2 = cell / (nc[0] * nc[1]);
      const std::size_t a0 = start[static_cast<std::size_t>(cell)], a1 = start[static_cast<std::size_t>(cell) + 1];
      for (std::size_t i = a0; i < a1; ++i) {
        // Its own cell: the particles after it, at the shift w_i - w_j.
        const double own[3] = {c.wx[i], c.wy[i], c.wz[i]};
        count_pairs(c, H, i, own, i + 1, a1, r_max2, dr, n_bins, buffer.data(), local.data());
        for (long d2 = 0; d2 <= reach[2]; ++d2) {
          const double g2 = gap(c.u2[i], k2 + d2, nc[2]);
          if (g2 * w(2) > limit) continue;
          long M2 = 0;
          const long c2 = wrap_index(k2 + d2, nc[2], M2);
          for (long d1 = d2 == 0 ? 0 : -reach[1]; d1 <= reach[1]; ++d1) {
            const double g1 = gap(c.u1[i], k1 + d1, nc[1]);
            const double rest = (limit / s_min) * (limit / s_min) - g1 * g1 - g2 * g2;
            if (g1 * w(1) > limit || rest < 0) continue;
            long M1 = 0;
            const long c1 = wrap_index(k1 + d1, nc[1], M1);
            // Cells K0 of the row whose interval meets [u0 - g0_max, u0 + g0_max].
            const double g0_max = std::min(std::sqrt(rest), limit / w(0)) * (1 + 1e-12) + 1e-15;
            long lo = static_cast<long>(std::floor((c.u0[i] - g0_max) * static_cast<double>(nc[0])));
            long hi = static_cast<long>(std::floor((c.u0[i] + g0_max) * static_cast<double>(nc[0])));
            lo = std::max(lo, k0 - reach[0]);
            hi = std::min(hi, k0 + reach[0]);
            if (d1 == 0 && d2 == 0) lo = std::max(lo, k0 + 1);  // its own row: the cells after its own
            // The run lo..hi in at most three pieces of one image each.
            for (long piece = lo; piece <= hi;) {
              long M0 = 0;
              const long first = wrap_index(piece, nc[0], M0);
              const long last = std::min(hi, piece + (nc[0] - 1 - first));  // to the end of this image
              const std::size_t row = static_cast<std::size_t>(nc[0] * (c1 + nc[1] * c2));
              const std::size_t j0 = start[row + static_cast<std::size_t>(first)];
              const std::size_t j1 = start[row + static_cast<std::size_t>(first + (last - piece)) + 1];
              // m = w_i + (the periods of the visited cells) - w_j.
              const double t[3] = {c.wx[i] + static_cast<double>(M0), c.wy[i] + static_cast<double>(M1),
                                   c.wz[i] + static_cast<double>(M2)};
              count_pairs(c, H, i, t, j0, j1, r_max2, dr, n_bins, buffer.data(), local.data());
              piece = last + 1;
            }
          }
        }
      }
    }
#pragma omp critical
    for (std::size_t q = 0; q < n_bins; ++q) total[q] += local[q];
  }
  h.pairs = std::move(total);
  return h;
}

}  // namespace jampack::fast
