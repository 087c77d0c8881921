// The fine grid and the spreading bins of the NUFFT (fast/structure_factor.hpp): their shapes and
// the spreader's buffer geometry, shared by the plan (cost and memory estimates), the point sort,
// the spreader, the FFT and the deconvolution. Internal to fast/ (namespace fast::nufft).
#pragma once
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>

#include "core/qvectors.hpp"
#include "fast/es_kernel.hpp"

namespace jampack::fast::nufft {

// Smallest even number >= n whose only prime factors are 2, 3, 5 (fast FFTW sizes).
inline long next_smooth_even(long n) {
  if (n < 2) n = 2;
  if (n % 2) ++n;
  for (;; n += 2) {
    long m = n;
    for (long p : {2L, 3L, 5L})
      while (m % p == 0) m /= p;
    if (m == 1) return n;
  }
}

struct GridShape {
  int dims;
  long n1, n2, n3;  // n3 = 1 in 2D
  long n1_padded() const { return 2 * (n1 / 2 + 1); }  // FFTW in-place r2c row length (reals)
  std::size_t reals() const { return static_cast<std::size_t>(n1_padded()) * n2 * n3; }
  long outer() const { return dims == 3 ? n3 : n2; }  // slab axis
  long middle() const { return dims == 3 ? n2 : 1; }
};

inline GridShape grid_shape(const QVectorSet& set, const EsKernel& kernel) {
  GridShape g{set.dims, 1, 1, 1};
  long* n[3] = {&g.n1, &g.n2, &g.n3};
  for (int a = 0; a < set.dims; ++a) {
    const long modes = 2L * set.max_reduced[a] + 1;
    *n[a] = next_smooth_even(std::max(static_cast<long>(std::ceil(kernel.upsampling * modes)),
                                      2L * kernel.width));
  }
  return g;
}

// Bytes of a pass: the fine grid and, per point, its sorted grid coordinates (8 per axis) plus 12
// (the 4-byte sort key and the 8 more this estimate has always carried as a margin).
inline std::size_t grid_and_point_bytes(const GridShape& g, std::size_t n_points) {
  return g.reals() * 8 + n_points * (8 * static_cast<std::size_t>(g.dims) + 8 + 4);
}


// Lanes of one kernel row: w rounded up to whole 8-double vectors. The coefficient table is stored
// with this row length (zeros in lanes c >= w), 64-byte aligned, so the Horner steps below are
// whole aligned vector operations with no scalar tail (at w = 9 the tail took a third of the
// spreading time).
constexpr int row_lanes(int w) { return 8 * ((w + 7) / 8); }

// Degrees the spreader is compiled for at width w: the fitted degrees (EsPolynomial::fit) of the
// two upsampling factors the automatic choice uses, 2 and 3, and max_spread_degree for anything
// else (upsampling 1.25, 4, ...: degrees <= 13 for sigma in [1.25, 4]). A fit of lower degree
// runs on the next instance up with zero leading coefficients (bitwise the same values).
constexpr int spread_degree_sigma2(int w) {
  constexpr int table[17] = {0, 0, 3, 6, 7, 6, 7, 8, 9, 10, 11, 11, 12, 12, 12, 12, 12};
  return table[w];
}
constexpr int spread_degree_sigma3(int w) {
  constexpr int table[17] = {0, 0, 3, 6, 7, 8, 9, 9, 9, 10, 11, 12, 13, 12, 13, 12, 12};
  return table[w];
}
constexpr int max_spread_degree = 16;

inline long wrap_index(long i, long n) {
  i %= n;
  return i < 0 ? i + n : i;
}

// Spreading goes through small bins. Points are sorted by the bin of their footprint's first cell
// (B cells per axis, x fastest); the points of one bin are spread into a private buffer that
// covers the bin plus the kernel's reach (so every update hits L1/L2 and every row is contiguous:
// no wrapping inside the hot loop), and the buffer is then added to the fine grid once, with
// periodic wrapping. Bins are 16^3 cells in 3D (16^2 in 2D): the buffer holds (16 + 8) x
// (16 + W - 1)^2 cells (110 kB at W = 9, in L2), and each grid cell is read and written
// ((16 + W - 1) / 16)^3 ~ 3.4 times by the add-back at W = 9, which is memory bound (the grid is far
// larger than the caches); the bin sizes compared: BENCHMARKS.md. Slabs (sort_points) are whole
// layers of bins: grids under 64 cells along z get fewer than 4 slabs, so 2 threads share their
// spreading less evenly.
struct BinShape {
  long b[3];      // cells per bin along x, y, z (b[2] = 1 in 2D), powers of two
  int log2_b[3];  // b = 2^log2_b: the per-point bin of sort_points is a shift, not a division
  long nb[3];     // bins per axis (nb[2] = 1 in 2D)
  std::size_t count() const { return static_cast<std::size_t>(nb[0] * nb[1] * nb[2]); }
};

constexpr long bin_cells_x = 16, bin_cells_y = 16, bin_cells_z = 16;  // (z: 3D only)

inline BinShape bin_shape(const GridShape& g) {
  BinShape s{{bin_cells_x, bin_cells_y, g.dims == 3 ? bin_cells_z : 1L}, {0, 0, 0}, {1, 1, 1}};
  for (int a = 0; a < 3; ++a) s.log2_b[a] = std::countr_zero(static_cast<unsigned long>(s.b[a]));
  const long n[3] = {g.n1, g.n2, g.n3};
  for (int a = 0; a < 3; ++a) s.nb[a] = (n[a] + s.b[a] - 1) / s.b[a];
  return s;
}

// Register-blocked spreading (the rows of a group of points). The points of a bin are grouped by
// the first cell of their footprint: its y and z cells, and which run of G x cells (of the bin's
// 16) it lies in. All points of a group add to the same W rows per plane (W planes in 3D, one in
// 2D), each over the same V vectors of x cells from G h: V = ceil((G - 1 + W) / 8) vectors hold a
// footprint starting at any of the G offsets. A row chunk's vectors are loaded into registers once
// per batch of points, every point of the batch adds (k_z[a] k_y[b]) k_x to them (its x row
// shifted to its offset and exactly 0 outside its W cells), and they are stored once. The loop is
// then bound by the V FMAs per point and row, not by one unaligned load and store per point and
// row as when each point was spread on its own (those split two cache lines 7 times in 8;
// BENCHMARKS.md). G trades FMAs against points per
// group: G = 8 (aligned vectors) up to W = 9, where V = 2 is the least any W > 8 needs; for wider
// kernels the largest G that keeps V = 2 (W = 10..13: G = 4, 1.5x fewer FMAs than V = 3 at G = 8;
// W = 14, 15: G = 2; W = 16: G = 1), with unaligned row loads and stores (once per batch, so their
// cache-line splits are amortised).
constexpr int group_cells(int w) {
  return w <= 9 ? 8 : static_cast<int>(std::bit_floor(static_cast<unsigned>(17 - w)));
}
constexpr int group_vectors(int w) { return (group_cells(w) - 1 + w + 7) / 8; }
// Doubles per row of a bin's buffer: the last group's vectors, rounded to whole 64-byte lines.
constexpr long buffer_row(int w) {
  return (group_cells(w) * (bin_cells_x / group_cells(w) - 1) + 8 * group_vectors(w) + 7) / 8 * 8;
}
// Rows per plane and planes of a bin's buffer: the bin plus the kernel's reach.
constexpr long buffer_rows(int w) { return bin_cells_y + w - 1; }
constexpr long buffer_planes(int w, int dims) { return dims == 3 ? bin_cells_z + w - 1 : 1; }

}  // namespace jampack::fast::nufft
