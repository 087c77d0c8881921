#include "fast/structure_factor.hpp"

#include <fftw3.h>
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "core/memory.hpp"

namespace jampack::fast {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Smallest even number >= n whose only prime factors are 2, 3, 5 (fast FFTW sizes).
long next_smooth_even(long n) {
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

GridShape grid_shape(const QVectorSet& set, const EsKernel& kernel) {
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
std::size_t grid_and_point_bytes(const GridShape& g, std::size_t n_points) {
  return g.reals() * 8 + n_points * (8 * static_cast<std::size_t>(g.dims) + 8 + 4);
}

double memory_limit_bytes(const SqOptions& o) {
  return o.memory_limit_gb > 0 ? o.memory_limit_gb * 1e9 : available_memory_bytes();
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
// (16 + W - 1)^2 cells (110 kB at W = 9, in L2 like the 43 kB of the 16 x 8 x 8 bins before), so
// each grid cell is read and written ~3.4 times by the add-back at W = 9 (16 x 8 x 8: 6 times,
// 16 x 4 x 4: 13.5, when the add-back took a fifth of the spreading at N = 1e7 on 270^3: memory
// bound, the grid is far larger than the caches). 16^3 against 16 x 8 x 8, one thread,
// alternating pairs: spread 0.90 / 0.91 at N = 1e7 q2 (w 9), 0.98 at 1e6 q1 (w 8, sigma 3);
// 32 x 16 x 16 0.99 at 1e7. Slabs (sort_points) are whole layers of bins: grids under 64 cells
// along z get fewer than 4 slabs, so 2 threads share their spreading less evenly.
struct BinShape {
  long b[3];      // cells per bin along x, y, z (b[2] = 1 in 2D), powers of two
  int log2_b[3];  // b = 2^log2_b: the per-point bin of sort_points is a shift, not a division
  long nb[3];     // bins per axis (nb[2] = 1 in 2D)
  std::size_t count() const { return static_cast<std::size_t>(nb[0] * nb[1] * nb[2]); }
};

constexpr long bin_cells_x = 16, bin_cells_y = 16, bin_cells_z = 16;  // (z: 3D only)

BinShape bin_shape(const GridShape& g) {
  BinShape s{{bin_cells_x, bin_cells_y, g.dims == 3 ? bin_cells_z : 1L}, {0, 0, 0}, {1, 1, 1}};
  for (int a = 0; a < 3; ++a) s.log2_b[a] = std::countr_zero(static_cast<unsigned long>(s.b[a]));
  const long n[3] = {g.n1, g.n2, g.n3};
  for (int a = 0; a < 3; ++a) s.nb[a] = (n[a] + s.b[a] - 1) / s.b[a];
  return s;
}

// 8 doubles as one GCC/Clang vector: one AVX-512 register (two AVX2 or four SSE registers where the
// CPU has no AVX-512: the compiler splits it). may_alias: they are loaded from and stored to
// double arrays; Vec8Unaligned for loads at any double's address.
typedef double Vec8 __attribute__((vector_size(64), may_alias));
typedef double Vec8Unaligned __attribute__((vector_size(64), may_alias, aligned(8)));

// Register-blocked spreading (the rows of a group of points). The points of a bin are grouped by
// the first cell of their footprint: its y and z cells, and which run of G x cells (of the bin's
// 16) it lies in. All points of a group add to the same W rows per plane (W planes in 3D, one in
// 2D), each over the same V vectors of x cells from G h: V = ceil((G - 1 + W) / 8) vectors hold a
// footprint starting at any of the G offsets. A row chunk's vectors are loaded into registers once
// per batch of points, every point of the batch adds (k_z[a] k_y[b]) k_x to them (its x row
// shifted to its offset and exactly 0 outside its W cells), and they are stored once. The loop is
// then bound by the V FMAs per point and row, not by one unaligned load and store per point and
// row as when each point was spread on its own (those split two cache lines 7 times in 8 and ran
// at ~3.5 cycles per row on the Xeon VM of BENCHMARKS.md). G trades FMAs against points per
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

template <int W>
struct GroupRows {
  static_assert(W >= 2 && W <= 16);
  static constexpr int cells = group_cells(W);
  static constexpr int log2_cells = std::countr_zero(static_cast<unsigned>(cells));
  static constexpr bool aligned = cells == 8;
  static constexpr int vectors = group_vectors(W);
#if defined(__AVX512F__)
  static constexpr int register_budget = 24;  // of 32 vector registers: the accumulators of a chunk
#else
  static constexpr int register_budget = 6;  // Vec8s = 12 of 16 AVX2 registers
#endif
  static constexpr int chunks = (W * vectors + register_budget - 1) / register_budget;
  static constexpr int rows_per_chunk = (W + chunks - 1) / chunks;
  static_assert((chunks - 1) * rows_per_chunk < W, "every row chunk is non-empty");
};

// Row vector v of a group's buffer row: aligned where G = 8.
template <int W>
inline Vec8 load_row(const double* p) {
  if constexpr (GroupRows<W>::aligned) return *reinterpret_cast<const Vec8*>(p);
  else return *reinterpret_cast<const Vec8Unaligned*>(p);
}
template <int W>
inline void store_row(double* p, Vec8 x) {
  if constexpr (GroupRows<W>::aligned) *reinterpret_cast<Vec8*>(p) = x;
  else *reinterpret_cast<Vec8Unaligned*>(p) = x;
}

// Points whose kernels are held at once (x rows and the z-y products: 41 kB at W = 9, in L2; 16
// spread 8% slower at N = 1e6, w = 12, where groups of ~18 points took two batches), and how
// many of them group_point_kernels evaluates together (their chains fill the registers).
constexpr int spread_batch = 32;
// (AVX-512; 4 points at W <= 8, 12 chains, spread 10% slower at N = 1e6, w = 8.)
#if defined(__AVX512F__)
constexpr int kernel_points = 2;
#else
constexpr int kernel_points = 1;
#endif

// Rows B0 .. B0 + NB - 1 (of W) of one plane of a group: rows[b LX + 8 v] is vector v of row b
// (LX a compile-time constant: the row addresses are then immediate offsets, where a runtime row
// length spilled the W row offsets to the stack and reloaded them for every chunk).
// k_z[a] k_y[b] of batch point p for this plane is zy[p zy_stride + b] for b < 8 and
// zy_hi[p zy_stride + (b - 8) CS] for b >= 8 (the layout of zy_layout), kx[p V + v] its x row.
template <int W, long LX, long CS, int B0, int NB>
inline void add_row_chunk(double* rows, int n_batch, const double* zy, const double* zy_hi,
                          long zy_stride, const Vec8* kx) {
  constexpr int V = GroupRows<W>::vectors;
  Vec8 acc[NB][V];
#pragma GCC unroll 16
  for (int rb = 0; rb < NB; ++rb)
#pragma GCC unroll 4
    for (int v = 0; v < V; ++v) acc[rb][v] = load_row<W>(rows + (B0 + rb) * LX + 8 * v);
  for (int p = 0; p < n_batch; ++p) {
    const double* z = zy + p * zy_stride;
    const double* z_hi = zy_hi + p * zy_stride;
    const Vec8* k = kx + p * V;
#pragma GCC unroll 16
    for (int rb = 0; rb < NB; ++rb) {
      const double s = B0 + rb < 8 ? z[B0 + rb] : z_hi[(B0 + rb - 8) * CS];
#pragma GCC unroll 4
      for (int v = 0; v < V; ++v) acc[rb][v] += s * k[v];
    }
  }
#pragma GCC unroll 16
  for (int rb = 0; rb < NB; ++rb)
#pragma GCC unroll 4
    for (int v = 0; v < V; ++v) store_row<W>(rows + (B0 + rb) * LX + 8 * v, acc[rb][v]);
}

template <int W, long LX, long CS, int... Chunk>
inline void add_plane(std::integer_sequence<int, Chunk...>, double* rows, int n_batch,
                      const double* zy, const double* zy_hi, long zy_stride, const Vec8* kx) {
  constexpr int RB = GroupRows<W>::rows_per_chunk;
  (add_row_chunk<W, LX, CS, Chunk * RB, std::min(RB, W - Chunk * RB)>(rows, n_batch, zy, zy_hi,
                                                                       zy_stride, kx),
   ...);
}

// Layout of a point's z-y products (zy_layout<W, Dims>::stride doubles per point, 64-byte
// multiples). 2D: k_y[b] at b. 3D: k_z[a] k_y[b] for b < 8 at 8 a + b (one 8-lane vector per
// plane), and each further column b >= 8 as the vector over planes k_z[a] k_y[b] at
// 8 W + 16 (b - 8) + a. At W = 9 a point stores 9 + 2 vectors instead of 9 x 2 whose second
// halves held one value each (the row loop read the 9th only).
template <int W, int Dims>
struct zy_layout {
  static constexpr long stride =
      Dims == 3 ? 8 * W + (W > 8 ? 16 * (W - 8) : 0) : row_lanes(W);
  static constexpr long plane(int a) { return Dims == 3 ? 8 * a : 0; }
  // zy_hi of plane a (add_row_chunk), and the step CS between its columns.
  static constexpr long plane_hi(int a) { return Dims == 3 ? 8 * W + a : 8; }
  static constexpr long column_step = Dims == 3 ? 16 : 1;
};

// The kernels of P points of one group. A point at grid coordinate u touches the W cells from
// start = ceil(u - W/2) per axis; its values phi(start + c - u), c = 0..W-1, come from the
// piecewise polynomial (EsPolynomial) in y = 2 (start - u + W/2) - 1 with one lane per c
// (lanes c >= W exactly 0: zero coefficients). The degree D is a compile-time constant (a runtime
// degree cost 20-30% of the spreading rate): the fitted coefficients are padded with zero leading
// terms up to D, which leaves every value bit for bit unchanged. The Dims axes of the P points are
// Dims P independent chains that share each coefficient load: Horner in y^2 over the coefficient
// pairs (a_2j + a_2j+1 y), ~D/2 dependent FMAs of 4 cycles each instead of D (3-5% of the spreading
// at w = 8 and 12, 8-10 alternating pairs; values change at rounding level, 5e-14 in S at tol
// 1e-9); one point at a time the chains left the FMA units idle most of the time (a profile,
// N = 1e6, w = 8). Outputs: the x row shifted to the point's offset in its group's window,
// lane j of window vector v = footprint cell c = 8 v + j - offset (offset = the point's first x
// cell - G h, 0..G-1; two two-source permutes of (0, row): an x table pre-shifted per offset cost
// twice the FMAs, on unaligned loads); and the z-y products k_z[a] k_y[b] (3D) or k_y[b] (2D),
// laid out as zy_layout says.
typedef long long Index8 __attribute__((vector_size(64)));
template <int W, int D, int Dims, int P>
inline void group_point_kernels(const double* a, const double (*u)[3], long x0, Vec8* kx, double* zy) {
  constexpr int V = GroupRows<W>::vectors, L = row_lanes(W), LV = L / 8;
  static_assert(V == 2 && LV <= 2, "the window shift below assumes 2 window vectors, rows of <= 16 lanes");
  a = std::assume_aligned<64>(a);
  double y[P][Dims];
  long offset[P];
  Vec8 k[P][Dims][LV];
#pragma GCC unroll 4
  for (int i = 0; i < P; ++i) {
#pragma GCC unroll 4
    for (int ax = 0; ax < Dims; ++ax) {
      const double s = std::ceil(u[i][ax] - 0.5 * W);
      y[i][ax] = 2.0 * (s - u[i][ax] + 0.5 * W) - 1.0;
      if (ax == 0) offset[i] = static_cast<long>(s) - x0;
#pragma GCC unroll 4
      for (int lv = 0; lv < LV; ++lv) {
        const Vec8 top = *reinterpret_cast<const Vec8*>(a + D * L + 8 * lv);
        k[i][ax][lv] = D % 2 ? top * y[i][ax] + *reinterpret_cast<const Vec8*>(a + (D - 1) * L + 8 * lv) : top;
      }
    }
  }
  // (The pairs a_2j + a_2j+1 y are off the chain through k.)
  for (int j = (D - 1) / 2 - D % 2; j >= 0; --j) {
#pragma GCC unroll 4
    for (int lv = 0; lv < LV; ++lv) {
      const Vec8 c0 = *reinterpret_cast<const Vec8*>(a + 2 * j * L + 8 * lv);
      const Vec8 c1 = *reinterpret_cast<const Vec8*>(a + (2 * j + 1) * L + 8 * lv);
#pragma GCC unroll 4
      for (int i = 0; i < P; ++i)
#pragma GCC unroll 4
        for (int ax = 0; ax < Dims; ++ax) {
          const double y1 = y[i][ax], y2 = y1 * y1;
          k[i][ax][lv] = k[i][ax][lv] * y2 + (c0 + c1 * y1);
        }
    }
  }
  const Index8 lane = {0, 1, 2, 3, 4, 5, 6, 7};
  const Vec8 zero = {};
#pragma GCC unroll 4
  for (int i = 0; i < P; ++i) {
    // Window lane j of vector v is lane 8 v + 8 + j - offset of (0, row lanes 0-7, row lanes 8-15).
    const Index8 from = lane + (8 - offset[i]);
    const Vec8 row_hi = LV == 2 ? k[i][0][LV - 1] : zero;
    kx[i * V] = __builtin_shuffle(zero, k[i][0][0], from);
    kx[i * V + 1] = __builtin_shuffle(k[i][0][0], row_hi, from);
    double* out = zy + i * zy_layout<W, Dims>::stride;
    if constexpr (Dims == 3) {
      // k_z (and k_y's lanes 8..W-1) go through memory: broadcast loads (load ports) instead of
      // lane permutes on the shuffle port, which the FMAs share (the empty asm keeps GCC from
      // forwarding the stored vectors into permutes).
      alignas(64) double kz_row[L], ky_row[L];
#pragma GCC unroll 4
      for (int lv = 0; lv < LV; ++lv) *reinterpret_cast<Vec8*>(kz_row + 8 * lv) = k[i][2][lv];
      if constexpr (W > 8) *reinterpret_cast<Vec8*>(ky_row + 8) = k[i][1][1];
      asm("" : : "r"(kz_row), "r"(ky_row) : "memory");
#pragma GCC unroll 16
      for (int pa = 0; pa < W; ++pa)
        *reinterpret_cast<Vec8*>(out + zy_layout<W, Dims>::plane(pa)) = kz_row[pa] * k[i][1][0];
#pragma GCC unroll 8
      for (int b = 8; b < W; ++b)
#pragma GCC unroll 2
        for (int lv = 0; lv < LV; ++lv)
          *reinterpret_cast<Vec8*>(out + zy_layout<W, Dims>::plane_hi(8 * lv) +
                                   zy_layout<W, Dims>::column_step * (b - 8)) = k[i][2][lv] * ky_row[b];
    } else {
#pragma GCC unroll 4
      for (int lv = 0; lv < LV; ++lv) *reinterpret_cast<Vec8*>(out + 8 * lv) = k[i][1][lv];
    }
  }
}

// Spreads the bins [bin_begin, bin_end) (points sorted by bin, coordinates local to their bin).
// A bin's points reach cells [origin, origin + extent + W - 1) per axis, extent = the bin's width
// clipped at the grid's end; exactly that region of the buffer is zeroed and added back, so two
// slabs of one parity never write the same cell (see sort_points for the slab thickness). Within a
// bin, points are taken group by group (GroupRows), in their sorted order within a group, so the
// order of the sums, and the grid, depend only on the input.
template <int W, int D, int Dims>
void spread_bins_of(const GridShape& g, const BinShape& bs, const double* a, const double* u,
                    const std::size_t* point_begin,
                    std::size_t bin_begin, std::size_t bin_end, double* grid) {
  constexpr int V = GroupRows<W>::vectors, planes = Dims == 3 ? W : 1;
  using ZS = zy_layout<W, Dims>;
  constexpr auto chunks = std::make_integer_sequence<int, GroupRows<W>::chunks>{};
  constexpr int G = GroupRows<W>::cells;
  constexpr long x_groups = bin_cells_x / G;  // per bin row
  constexpr long lx = buffer_row(W), ly = buffer_rows(W), lz = buffer_planes(W, Dims);
  if (bs.b[0] != bin_cells_x || bs.b[1] != bin_cells_y || bs.b[2] != (Dims == 3 ? bin_cells_z : 1))
    throw NumericalError("spread_bins: bins are not the shape the spreader is compiled for");
  std::vector<double> storage(static_cast<std::size_t>(lx * ly * lz) + 8);
  double* buf = storage.data() + (8 - reinterpret_cast<std::uintptr_t>(storage.data()) / 8 % 8) % 8;  // 64-byte aligned rows
  const int n_groups = static_cast<int>(x_groups * bin_cells_y * (Dims == 3 ? bin_cells_z : 1));
  std::vector<std::uint32_t> group_begin(n_groups + 1), group_of;
  std::vector<double> grouped;  // the bin's coordinates in group order, 3 per point
  alignas(64) Vec8 kx[spread_batch * V];
  alignas(64) double zy[spread_batch * ZS::stride];
  const long n1p = g.n1_padded();
  const long n[3] = {g.n1, g.n2, g.n3};
  for (std::size_t bin = bin_begin; bin < bin_end; ++bin) {
    const std::size_t p0 = point_begin[bin], p1 = point_begin[bin + 1];
    if (p0 == p1) continue;
    const long bin_index[3] = {static_cast<long>(bin % bs.nb[0]),
                               static_cast<long>(bin / bs.nb[0] % bs.nb[1]),
                               static_cast<long>(bin / (bs.nb[0] * bs.nb[1]))};
    long origin[3], reach[3];
    for (int ax = 0; ax < 3; ++ax) {
      origin[ax] = bin_index[ax] * bs.b[ax];
      reach[ax] = ax < Dims ? std::min(bs.b[ax], n[ax] - origin[ax]) + W - 1 : 1;
    }
    for (long z = 0; z < reach[2]; ++z)
      for (long y = 0; y < reach[1]; ++y) std::fill_n(buf + (z * ly + y) * lx, reach[0], 0.0);
    // Group of each point: (z cell, y cell, run of G x cells) of its footprint's first cell, in [0, b) per
    // axis (sort_points); a stable counting sort of the bin's points by group.
    const std::size_t count = p1 - p0;
    if (group_of.size() < count) {
      group_of.resize(count);
      grouped.resize(3 * count);
    }
    std::fill(group_begin.begin(), group_begin.end(), 0u);
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t p = p0 + i;
      const double* up = u + Dims * p;
      const long sx = static_cast<long>(std::ceil(up[0] - 0.5 * W)),
                 sy = static_cast<long>(std::ceil(up[1] - 0.5 * W)),
                 sz = Dims == 3 ? static_cast<long>(std::ceil(up[2] - 0.5 * W)) : 0;
      const auto grp = static_cast<std::uint32_t>((sz * bin_cells_y + sy) * x_groups + (sx >> GroupRows<W>::log2_cells));
      group_of[i] = grp;
      ++group_begin[grp + 1];
    }
    for (int k = 0; k < n_groups; ++k) group_begin[k + 1] += group_begin[k];
    for (std::size_t i = 0; i < count; ++i) {
      double* to = grouped.data() + 3 * group_begin[group_of[i]]++;
      const double* up = u + Dims * (p0 + i);
      to[0] = up[0];
      to[1] = up[1];
      to[2] = Dims == 3 ? up[2] : 0.0;
    }
    // (group_begin[k] now holds the end of group k.)
    std::uint32_t begin = 0;
    for (int grp = 0; grp < n_groups; ++grp) {
      const std::uint32_t end = group_begin[grp];
      if (begin == end) continue;
      const long h = grp % x_groups, y0 = grp / x_groups % bin_cells_y, z0 = grp / (x_groups * bin_cells_y);
      double* group_rows = buf + (z0 * ly + y0) * lx + G * h;
      // Batches of near-equal size (18 points as 9 + 9, not 16 + 2: each batch loads and stores
      // the group's rows once).
      // (64-bit: n_in_group * j overflows 32 bits for groups of more than ~370k points.)
      const std::size_t n_in_group = end - begin;
      const std::size_t n_batches = (n_in_group + spread_batch - 1) / spread_batch;
      for (std::size_t j = 0; j < n_batches; ++j) {
        // (Most groups are one batch: no 64-bit divisions, ~40 cycles each, for them.)
        const std::size_t q = n_batches == 1 ? begin : begin + n_in_group * j / n_batches;
        const std::size_t q_end = n_batches == 1 ? end : begin + n_in_group * (j + 1) / n_batches;
        const int n_batch = static_cast<int>(q_end - q);
        const auto* batch_u = reinterpret_cast<const double(*)[3]>(grouped.data() + 3 * q);
        int i = 0;
        for (; i + kernel_points <= n_batch; i += kernel_points)
          group_point_kernels<W, D, Dims, kernel_points>(a, batch_u + i, G * h, kx + i * V,
                                                         zy + i * ZS::stride);
        for (; i < n_batch; ++i)
          group_point_kernels<W, D, Dims, 1>(a, batch_u + i, G * h, kx + i * V, zy + i * ZS::stride);
        for (int pa = 0; pa < planes; ++pa)
          add_plane<W, lx, ZS::column_step>(chunks, group_rows + pa * ly * lx, n_batch,
                                            zy + ZS::plane(pa), zy + ZS::plane_hi(pa), ZS::stride, kx);
      }
      begin = end;
    }
    // Add the buffer to the grid; x wraps at most once (n1 >= 2W), and only near x = n1.
    const long x_direct = std::min(reach[0], g.n1 - origin[0]);
    // (Rows and planes wrap by counting: a 64-bit division per row took 4% of the spreading.)
    for (long z = 0, gz = Dims == 3 ? origin[2] : 0; z < reach[2]; ++z) {
      for (long y = 0, gy = origin[1]; y < reach[1]; ++y) {
        double* __restrict row = grid + (gz * g.n2 + gy) * n1p;
        const double* __restrict src = buf + (z * ly + y) * lx;
#pragma omp simd
        for (long x = 0; x < x_direct; ++x) row[origin[0] + x] += src[x];
        for (long x = x_direct; x < reach[0]; ++x) row[origin[0] + x - g.n1] += src[x];
        if (++gy == g.n2) gy = 0;
      }
      if (Dims == 3 && ++gz == g.n3) gz = 0;
    }
  }
}

template <int W, int D>
void spread_bins(const GridShape& g, const BinShape& bs, const double* a, const double* u,
                 const std::size_t* point_begin,
                 std::size_t bin_begin, std::size_t bin_end, double* grid) {
  if (g.dims == 3)
    spread_bins_of<W, D, 3>(g, bs, a, u, point_begin, bin_begin, bin_end, grid);
  else
    spread_bins_of<W, D, 2>(g, bs, a, u, point_begin, bin_begin, bin_end, grid);
}
using SpreadFn = void (*)(const GridShape&, const BinShape&, const double*, const double*,
                          const std::size_t*, std::size_t, std::size_t, double*);

struct Spreader {
  SpreadFn spread;
  int degree;  // coefficients are padded to this degree
};

template <int W>
Spreader spreader_for(int fitted_degree) {
  constexpr int d2 = spread_degree_sigma2(W), d3 = spread_degree_sigma3(W);
  constexpr int lo = d2 < d3 ? d2 : d3, hi = d2 < d3 ? d3 : d2;
  if (fitted_degree <= lo) return {&spread_bins<W, lo>, lo};
  if constexpr (hi != lo)
    if (fitted_degree <= hi) return {&spread_bins<W, hi>, hi};
  return {&spread_bins<W, max_spread_degree>, max_spread_degree};
}

// The one runtime -> compile-time dispatch point for the kernel width and degree.
Spreader spreader_dispatch(int w, int fitted_degree) {
  if (fitted_degree > max_spread_degree)
    throw NumericalError(fmt::format("the width-{} kernel polynomial has degree {} > {}", w,
                                     fitted_degree, max_spread_degree));
  switch (w) {
    case 2: return spreader_for<2>(fitted_degree);
    case 3: return spreader_for<3>(fitted_degree);
    case 4: return spreader_for<4>(fitted_degree);
    case 5: return spreader_for<5>(fitted_degree);
    case 6: return spreader_for<6>(fitted_degree);
    case 7: return spreader_for<7>(fitted_degree);
    case 8: return spreader_for<8>(fitted_degree);
    case 9: return spreader_for<9>(fitted_degree);
    case 10: return spreader_for<10>(fitted_degree);
    case 11: return spreader_for<11>(fitted_degree);
    case 12: return spreader_for<12>(fitted_degree);
    case 13: return spreader_for<13>(fitted_degree);
    case 14: return spreader_for<14>(fitted_degree);
    case 15: return spreader_for<15>(fitted_degree);
    case 16: return spreader_for<16>(fitted_degree);
  }
  throw NumericalError(fmt::format("no spreader for kernel width {}", w));
}

struct FftwFree {
  void operator()(double* p) const { fftw_free(p); }
};

std::mutex fftw_planner_mutex;  // FFTW's planner is not thread-safe

// Points sorted by bin (bins ordered outer axis slowest, x fastest), coordinates in grid units
// relative to the first cell of their bin, dims per point side by side (the scatter of the sort
// writes one 16- or 24-byte run per point: as three arrays it missed the cache three times).
struct SortedPoints {
  BinShape bins;
  UninitializedArray<double> u;  // u[dims p + axis]
  std::vector<std::size_t> point_begin;  // bins.count() + 1 offsets into the sorted arrays
  std::vector<std::size_t> slab_begin;   // K + 1 bin indices: slab k = bins [slab_begin[k], slab_begin[k+1])
};

SortedPoints sort_points(const FractionalPoints& pts, int fold, const GridShape& g, int w,
                         int threads) {
  const std::size_t n = pts.size();
  const int d = pts.dims;
  SortedPoints sp;
  sp.bins = bin_shape(g);
  const BinShape& bs = sp.bins;
  const int outer_axis = d - 1;
  // Slabs along the outer axis made of whole bin layers, layers_per_slab or more each (>= w cells
  // of complete layers, or w - 1 with the partial last layer below), an even number of
  // them (parity colouring needs slab K-1 and slab 0 to differ in parity); one slab if the grid is
  // too thin. A bin's points reach at most w - 1 cells past its layer, so slabs k and k + 2 never
  // write the same cell, provided every slab is at least w - 1 cells thick: a last, partial layer
  // (the grid's length is not a multiple of the bin's) thinner than that joins the layer before
  // it. (Counted as a layer of its own it could be a slab by itself, and slab K - 2 then reached
  // through it, periodically, into slab 0 of the same parity: a race, seen with 16-cell layers as
  // nondeterministic errors of up to 15 tol in test_compare_sq.)
  const long layers = bs.nb[outer_axis], layer_cells = bs.b[outer_axis];
  const long last_layer_cells = g.outer() - (layers - 1) * layer_cells;
  const long slab_layers = last_layer_cells >= w - 1 ? layers : layers - 1;
  const long layers_per_slab = (w + layer_cells - 1) / layer_cells;
  // K a multiple of 4 where the grid allows (each parity then splits into whole rounds for 1, 2
  // or 4 threads: 10 slabs on 2 threads took 3 rounds of 5 slabs per parity, 8 slabs take 2 of
  // fewer, thicker ones, ~17% faster at N = 1e6 on 90^3). K must not depend on the thread count:
  // the slab boundaries fix the order in which cells receive contributions.
  const long K_max = slab_layers / layers_per_slab;
  const long K = K_max >= 4 ? K_max - K_max % 4 : K_max >= 2 ? 2 : 1;
  const std::size_t bins_per_layer = bs.count() / static_cast<std::size_t>(layers);
  sp.slab_begin.resize(K + 1);
  for (long k = 0; k < K; ++k)
    sp.slab_begin[k] = static_cast<std::size_t>(k * slab_layers / K) * bins_per_layer;
  sp.slab_begin[K] = static_cast<std::size_t>(layers) * bins_per_layer;
  const std::size_t n_keys = bs.count();
  if (n_keys >= std::numeric_limits<std::uint32_t>::max())
    throw ResourceError(fmt::format("the fine grid {}x{}x{} has too many spreading bins", g.n1, g.n2, g.n3));
  UninitializedArray<std::uint32_t> key(n);
  const long ns[3] = {g.n1, g.n2, g.n3};
  const double half = 0.5 * w;
  auto folded = [fold](double s) {
    if (fold == 1) return s;
    const double t = fold * s;
    const double r = t - std::floor(t);
    return r >= 1.0 ? 0.0 : r;
  };
  // Per axis: u = s n in [0, n), first footprint cell start = ceil(u - w/2) in [-w/2, n), wrapped
  // into [0, n) by one conditional add (no integer division in the per-point loops: a 64-bit
  // idiv costs 40-90 cycles, and there were four per point and axis).
  auto wrap_once = [](long i, long n_axis) {
    i += i < 0 ? n_axis : 0;
    return i >= n_axis ? i - n_axis : i;
  };
  // u = s n, rounded once. Written as fma(s, n, 0) so that the compiler cannot fuse the product
  // into the subtraction that follows (-ffp-contract=fast): the key pass and the scatter must
  // find the same first cell for every point, and each of them is free to contract differently.
  auto grid_coordinate = [](double s, long n_axis) { return std::fma(s, static_cast<double>(n_axis), 0.0); };
  // ceil(v) as truncation plus one below v (equal to std::ceil for |v| < 2^52): GCC turns
  // (long) std::ceil(v) into lceil, which it does not vectorise (the scalar scatter below keeps
  // std::ceil, which is faster there and gives the same integers).
  auto ceil_to_long = [](double v) {
    const long t = static_cast<long>(v);
    return t + (static_cast<double>(t) < v);
  };
  auto first_cell = [half, wrap_once, ceil_to_long](double u, long n_axis) {
    return wrap_once(ceil_to_long(u - half), n_axis);
  };
  if (d == 3 && fold == 1) {
    // The common case (3D, unfolded) as one vectorised loop over points; the same keys.
    const double* s = pts.s.data();
    const long n0 = ns[0], n1 = ns[1], n2 = ns[2], nb0 = bs.nb[0], nb1 = bs.nb[1];
    const int b0 = bs.log2_b[0], b1 = bs.log2_b[1], b2 = bs.log2_b[2];
    std::uint32_t* keys = key.data();
#pragma omp parallel for simd num_threads(threads) schedule(static)
    for (long j = 0; j < static_cast<long>(n); ++j) {
      const long c0 = first_cell(grid_coordinate(s[3 * j], n0), n0),
                 c1 = first_cell(grid_coordinate(s[3 * j + 1], n1), n1),
                 c2 = first_cell(grid_coordinate(s[3 * j + 2], n2), n2);
      keys[j] = static_cast<std::uint32_t>(((c2 >> b2) * nb1 + (c1 >> b1)) * nb0 + (c0 >> b0));
    }
  } else {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long j = 0; j < static_cast<long>(n); ++j) {
      std::size_t k = 0;
      for (int a = d - 1; a >= 0; --a) {
        const long c = first_cell(grid_coordinate(folded(pts.s[d * j + a]), ns[a]), ns[a]);
        k = k * static_cast<std::size_t>(bs.nb[a]) + static_cast<std::size_t>(c >> bs.log2_b[a]);
      }
      key[j] = static_cast<std::uint32_t>(k);
    }
  }
  // Stable counting sort by key, in parallel: thread t owns the points [t n/T, (t+1) n/T) and writes
  // them, in their original order, after those of threads < t with the same key. The result is
  // the serial stable order whatever T is, so the spreading order (and every grid sum) is too.
  const int T = std::max(1, threads);
  std::vector<std::size_t> offset(static_cast<std::size_t>(T) * n_keys, 0);
  auto chunk_begin = [n, T](int t) { return n * static_cast<std::size_t>(t) / T; };
  // (Loops over chunks, not thread ids: correct even if OpenMP grants fewer threads than T.)
#pragma omp parallel for num_threads(T) schedule(static, 1)
  for (int t = 0; t < T; ++t) {
    std::size_t* count = offset.data() + static_cast<std::size_t>(t) * n_keys;
    // (Bounds hoisted: through `count` the compiler cannot prove them loop-invariant and would
    // redo the 64-bit division per point.)
    const std::size_t j0 = chunk_begin(t), j1 = chunk_begin(t + 1);
    for (std::size_t j = j0; j < j1; ++j) ++count[key[j]];
  }
  sp.point_begin.assign(n_keys + 1, 0);
  std::size_t running = 0;
  for (std::size_t k = 0; k < n_keys; ++k) {
    sp.point_begin[k] = running;
    for (int t = 0; t < T; ++t) {
      std::size_t& c = offset[static_cast<std::size_t>(t) * n_keys + k];
      const std::size_t count = c;
      c = running;  // becomes thread t's write cursor for key k
      running += count;
    }
  }
  sp.point_begin[n_keys] = running;
  sp.u = UninitializedArray<double>(static_cast<std::size_t>(d) * n);
  double* out = sp.u.data();
  // Local coordinate = (u - start) + (wrapped start - bin origin). Both terms are exact in
  // floating point (an integer subtracted from u, then a small integer added), so the kernel
  // values equal those of the unsorted point bit for bit.
#pragma omp parallel for num_threads(T) schedule(static, 1)
  for (int t = 0; t < T; ++t) {
    std::size_t* cursor = offset.data() + static_cast<std::size_t>(t) * n_keys;
    const std::size_t j0 = chunk_begin(t), j1 = chunk_begin(t + 1);
    for (std::size_t j = j0; j < j1; ++j) {
      const std::size_t p = cursor[key[j]]++;
      for (int a = 0; a < d; ++a) {
        const double u = grid_coordinate(folded(pts.s[d * j + a]), ns[a]);
        const long start = static_cast<long>(std::ceil(u - half));  // = ceil_to_long (faster here)
        const long wrapped = wrap_once(start, ns[a]);
        out[d * p + a] = (u - static_cast<double>(start)) + static_cast<double>(wrapped & (bs.b[a] - 1));
      }
    }
  }
  return sp;
}

// The fitted polynomial of a kernel and its aliasing error at the kernel's upsampling, computed
// once per process (a fit takes 2-8 ms: a plan at sigma 3 compares two kernels, and the pass then
// spreads one of them).
struct FittedKernel {
  EsPolynomial poly;
  double aliasing_error;
};
const FittedKernel& fitted(const EsKernel& k) {
  static std::mutex mutex;
  static std::map<std::tuple<int, double, double>, FittedKernel> cache;
  std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_tuple(k.width, k.beta, k.upsampling);
  auto it = cache.find(key);
  if (it == cache.end()) {
    EsPolynomial p = EsPolynomial::fit(k);
    const double e = p.aliasing_error(k.upsampling);
    it = cache.emplace(key, FittedKernel{std::move(p), e}).first;
  }
  return it->second;  // (std::map: references stay valid as the cache grows)
}

struct PassResult {
  std::vector<double> S;
  double s_max = 0;
};

PassResult run_pass(const FractionalPoints& pts, const QVectorSet& set, const EsKernel& kernel,
                    int threads, SqReport& rep) {
  const GridShape g = grid_shape(set, kernel);
  rep.grid = {g.n1, g.n2, g.n3};
  rep.modes = {set.max_reduced[0], set.max_reduced[1], set.dims == 3 ? set.max_reduced[2] : 0};
  const std::size_t n = pts.size();

  auto t0 = Clock::now();
  SortedPoints sp = sort_points(pts, set.fold, g, kernel.width, threads);
  rep.seconds_sort += seconds_since(t0);

  t0 = Clock::now();
  std::unique_ptr<double, FftwFree> grid(fftw_alloc_real(g.reals()));
  if (!grid) throw ResourceError(fmt::format("could not allocate the {:.2f} GB fine grid",
                                             g.reals() * 8e-9));
  double* G = grid.get();
  advise_huge_pages(G, g.reals() * sizeof(double));
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long i = 0; i < static_cast<long>(g.reals()); ++i) G[i] = 0.0;
  const EsPolynomial& poly = fitted(kernel).poly;
  const Spreader spreader = spreader_dispatch(kernel.width, poly.degree);
  const SpreadFn spread = spreader.spread;
  // Coefficients a[d][c] at d * L + c, L = row_lanes(w) (zero for c >= w and d > fitted degree),
  // 64-byte aligned (group_point_kernels).
  const std::size_t lanes = static_cast<std::size_t>(row_lanes(kernel.width));
  std::vector<double> table((spreader.degree + 1) * lanes + 8, 0.0);
  double* padded = table.data() + (8 - reinterpret_cast<std::uintptr_t>(table.data()) / 8 % 8) % 8;
  for (int d = 0; d <= poly.degree; ++d)
    std::copy_n(poly.coefficients.begin() + d * kernel.width, kernel.width, padded + d * lanes);
  rep.kernel_degree = poly.degree;
  const long K = static_cast<long>(sp.slab_begin.size()) - 1;
  for (int parity = 0; parity < 2; ++parity) {
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (long k = parity; k < K; k += 2)
      spread(g, sp.bins, padded, sp.u.data(), sp.point_begin.data(),
             sp.slab_begin[k], sp.slab_begin[k + 1], G);
    if (K == 1) break;
  }
  rep.bytes = std::max(rep.bytes, grid_and_point_bytes(g, n));
  sp = SortedPoints{};
  rep.seconds_spread += seconds_since(t0);

  t0 = Clock::now();
  fftw_plan plan;
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex);
    fftw_plan_with_nthreads(threads);
    auto* out = reinterpret_cast<fftw_complex*>(G);
    plan = set.dims == 3
               ? fftw_plan_dft_r2c_3d(static_cast<int>(g.n3), static_cast<int>(g.n2),
                                      static_cast<int>(g.n1), G, out, FFTW_ESTIMATE)
               : fftw_plan_dft_r2c_2d(static_cast<int>(g.n2), static_cast<int>(g.n1), G, out,
                                      FFTW_ESTIMATE);
  }
  if (!plan) throw NumericalError("FFTW could not create a plan for the fine grid");
  fftw_execute(plan);
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex);
    fftw_destroy_plan(plan);
  }
  rep.seconds_fft += seconds_since(t0);

  t0 = Clock::now();
  // Deconvolution factors 1/phi_hat(h/n) for |h| <= M per axis, phi_hat the transform of the
  // kernel the spreader used (the piecewise polynomial; even to rounding).
  std::array<std::vector<double>, 3> inv_hat;
  const long ns[3] = {g.n1, g.n2, g.n3};
  for (int a = 0; a < set.dims; ++a) {
    inv_hat[a].resize(set.max_reduced[a] + 1);
    for (int h = 0; h <= set.max_reduced[a]; ++h)
      inv_hat[a][h] = 1.0 / poly.fourier(static_cast<double>(h) / ns[a]);
  }
  const auto* F = reinterpret_cast<const std::complex<double>*>(G);
  const long row = g.n1 / 2 + 1;
  PassResult res;
  res.S.resize(set.size());
  const double inv_n = n ? 1.0 / static_cast<double>(n) : 0.0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const int h = set.hkl[i][0] / set.fold, k = set.hkl[i][1] / set.fold,
              l = set.hkl[i][2] / set.fold;  // h >= 0 in the half space
    std::size_t idx;
    double c = inv_hat[0][h] * inv_hat[1][std::abs(k)];
    if (set.dims == 3) {
      idx = (static_cast<std::size_t>(wrap_index(l, g.n3)) * g.n2 + wrap_index(k, g.n2)) * row + h;
      c *= inv_hat[2][std::abs(l)];
    } else {
      idx = static_cast<std::size_t>(wrap_index(k, g.n2)) * row + h;
    }
    const double s = std::norm(F[idx] * c) * inv_n;
    res.S[i] = s;
    res.s_max = std::max(res.s_max, s);
  }
  rep.seconds_deconvolve += seconds_since(t0);
  return res;
}

}  // namespace

std::string SqReport::summary() const {
  return fmt::format(
      "nufft: kernel w={} beta={:.4g} degree={} upsampling={} eps_kernel={:.3g} grid={}x{}x{} modes<={},{},{} "
      "S_bound={:.4g} S_max={:.4g} predicted_error<={:.3g} (rounding {:.2g}) passes={} bytes={} "
      "t_sort={:.3f}s t_spread={:.3f}s t_fft={:.3f}s t_deconv={:.3f}s",
      kernel.width, kernel.beta, kernel_degree, kernel.upsampling, eps_kernel, grid[0], grid[1], grid[2],
      modes[0], modes[1], modes[2], s_bound, s_max_found, predicted_error, rounding_floor, passes,
      bytes,
      seconds_sort, seconds_spread, seconds_fft, seconds_deconvolve);
}

// eps_k = tol / (2 S_b kappa). FINUFFT's eps is an l2 average over modes; the largest single-mode
// error exceeds it for few points (coherent images: measured 1.5 tol with kappa = 1 for N = 2) and
// at upsampling 1.25 (1.6 tol with kappa = 1 for N = 2000), hence the margins kappa = 4 at
// upsampling 2 and 16 otherwise; compare/ measures the result.
//
// FINUFFT's width rule for sigma != 2 is less conservative than its sigma = 2 rule (at sigma = 3,
// tol 1e-9 the compare suite measured 1.05 tol with kappa = 16), so at any other sigma the width
// is then raised until the kernel's aliasing error (EsPolynomial::aliasing_error: rms over point
// offsets at the worst mode of the band) is at most that of the sigma = 2 kernel the same tol and
// S_b would use: every upsampling gets the accuracy the gate validates at sigma = 2.
static double kernel_eps(double tol, double s_bound, double upsampling) {
  const double kappa = upsampling == 2.0 ? 4.0 : 16.0;
  return tol / (2.0 * s_bound * kappa);
}

static EsKernel kernel_for(double tol, double s_bound, double upsampling, double* eps_k) {
  *eps_k = kernel_eps(tol, s_bound, upsampling);
  EsKernel k = EsKernel::for_tolerance(std::min(*eps_k, 0.1), upsampling);
  if (upsampling == 2.0) return k;
  double eps_2;
  const EsKernel reference = kernel_for(tol, s_bound, 2.0, &eps_2);
  const double target = fitted(reference).aliasing_error;
  while (fitted(k).aliasing_error > target) {
    if (k.width == EsKernel::max_width)
      throw NumericalError(fmt::format(
          "tol = {:.3g} needs a kernel wider than {} at upsampling {}; use upsampling 2, a looser "
          "tolerance, or --method reference", tol, EsKernel::max_width, upsampling));
    k = EsKernel::with_width(k.width + 1, upsampling);
  }
  // The kernel is then as accurate as the sigma-2 one, no more is claimed: the predicted error
  // (SqReport::predicted_error) uses the sigma-2 eps_k.
  *eps_k = std::max(*eps_k, eps_2);
  return k;
}

// Relative run time of a plan (spreading + FFT), for the automatic upsampling. Spreading (ns, the
// spread phase with the zeroing of the grid) by the model of the grouped spreader:
//   N (0.43 R + 1.07 K) + groups (1.50 R) + bins (2.95 B),
// R = W^(dims-1) V vector FMAs per point (W^(dims-1) rows of V vectors), K = LV (dims D + 2 P) the
// vector operations of a point's kernels (dims Horner chains of LV = ceil(W / 8) vectors and
// degree D, and P = W planes (1 in 2D) of z-y products), groups = the expected number of non-empty
// point groups (each loads and stores its R row vectors once per batch: cells / G (1 - exp(-G N /
// cells)) for uniform points), B = buffer cells per bin (zeroed, added to the grid). Fitted
// (non-negative least squares) to 24 configurations x 2 one-thread runs of compare/bench
// bench_spread on the Xeon VM of BENCHMARKS.md (N = 1e6 random, q_max 0.7, 1, 1.5, 2, tol 1e-3 /
// 1e-6 / 1e-9, upsampling 2 and 3: grids 48^3-180^3, w 6-12): rms relative residual 17% (the
// session-9 model without K: 23%, which missed that the 2-vector kernels of W > 8 cost twice those
// of W <= 8, and so chose sigma 2, w 9 at N = 1e6, q_max 1, tol 1e-6 where sigma 3, w 8 spreads
// 1.5x faster). It orders sigma 2 against 3 as measured in 10 of the 12 pairs; the two others differ
// by less than 15%. FFT ~1.1 ns per cell and log2(cells). Only the ratio between two plans matters.
double plan_cost(const QVectorSet& set, std::size_t n_points, const EsKernel& kernel) {
  const GridShape g = grid_shape(set, kernel);
  const int w = kernel.width;
  const double cells = static_cast<double>(g.n1) * g.n2 * g.n3;
  const double n = static_cast<double>(n_points);
  const double rows = set.dims == 3 ? double(w) * w : double(w);
  const double R = rows * group_vectors(w);
  const double planes = set.dims == 3 ? w : 1;
  const double K = (w + 7) / 8 * (set.dims * fitted(kernel).poly.degree + 2 * planes);
  const double G = group_cells(w);
  const double groups = cells / G * -std::expm1(-G * n / std::max(cells, 1.0));
  const BinShape bs = bin_shape(g);
  const double buffer_cells =
      static_cast<double>(buffer_row(w)) * buffer_rows(w) * buffer_planes(w, set.dims);
  const double spread = n * (0.43 * R + 1.07 * K) + groups * 1.50 * R +
                        static_cast<double>(bs.count()) * 2.95 * buffer_cells;
  const double fft_cells = static_cast<double>(g.reals());
  return spread + fft_cells * 1.1 * std::log2(fft_cells);
}

// The kernel of a pass: at options.upsampling if set, else (0 = automatic) at 2 or 3, whichever
// plan_cost prefers at this tol and S_b, provided its grid fits the memory limit. A larger sigma
// allows a narrower kernel for the same accuracy, so it wins where the grid is small next to the
// points (N = 1e6 at q sigma <= 1: w = 8 on 90^3 instead of w = 9 on 60^3); sigma = 2 wins where
// the FFT and its memory dominate. (The sigma-3 width is first bounded below by FINUFFT's rule,
// which needs no polynomial fit, so a plan sigma 3 cannot win costs one cached 2-8 ms fit at
// most: plan_cost reads the degree of the kernel polynomial.)
EsKernel kernel_for_pass(const QVectorSet& set, std::size_t n_points, const SqOptions& o,
                         double s_bound, double* eps_k) {
  if (o.upsampling > 0) return kernel_for(o.tol, s_bound, o.upsampling, eps_k);
  double eps_2, eps_3;
  const EsKernel k2 = kernel_for(o.tol, s_bound, 2.0, &eps_2);
  *eps_k = eps_2;
  const double cost_2 = plan_cost(set, n_points, k2);
  const double eps_3_rule = kernel_eps(o.tol, s_bound, 3.0);
  if (eps_3_rule >= 0.1) return k2;
  EsKernel k3;
  try {
    k3 = EsKernel::for_tolerance(eps_3_rule, 3.0);
    const double bytes3 = static_cast<double>(grid_and_point_bytes(grid_shape(set, k3), n_points));
    if (bytes3 > memory_limit_bytes(o) || plan_cost(set, n_points, k3) >= cost_2) return k2;
    k3 = kernel_for(o.tol, s_bound, 3.0, &eps_3);
  } catch (const NumericalError&) {
    return k2;  // tol beyond the width-16 kernel at sigma 3
  }
  if (plan_cost(set, n_points, k3) >= cost_2) return k2;
  *eps_k = eps_3;
  return k3;
}

std::size_t estimate_bytes(const QVectorSet& set, std::size_t n_points, const SqOptions& o) {
  double eps_k;
  // (Automatic upsampling falls back to 2, the smaller grid, when 3 would not fit.)
  const EsKernel kernel =
      kernel_for(o.tol, o.s_bound_guess, o.upsampling > 0 ? o.upsampling : 2.0, &eps_k);
  const GridShape g = grid_shape(set, kernel);
  return grid_and_point_bytes(g, n_points) + set.size() * 8;
}

void check_memory(const QVectorSet& set, std::size_t n_points, const SqOptions& o) {
  const double need = static_cast<double>(estimate_bytes(set, n_points, o));
  const double limit = memory_limit_bytes(o);
  if (need > limit)
    throw ResourceError(fmt::format(
        "the fast S(q) needs about {:.2f} GB (fine grid for |h|,|k|,|l| <= {},{},{} at upsampling "
        "{}) but {:.2f} GB are available; use a smaller --qmax, --fold M to reach high q on a "
        "sub-lattice, --upsampling 1.25, or --max-memory to raise the limit",
        need * 1e-9, set.max_reduced[0], set.max_reduced[1], set.max_reduced[2],
        o.upsampling > 0 ? o.upsampling : 2.0,
        limit * 1e-9));
}

std::vector<double> structure_factor(const FractionalPoints& points, const QVectorSet& set,
                                     const SqOptions& options, SqReport* report) {
  if (!(options.tol > 0) || !std::isfinite(options.tol))
    throw InputError(fmt::format("tol = {} must be a positive number", options.tol));
  if (points.dims != set.dims)
    throw InputError(fmt::format("points are {}D but the q-vector set is {}D", points.dims, set.dims));
  if (points.size() == 0)
    throw InputError("S(q) of no particles is not defined (|sum|^2 / N with N = 0)");
  static std::once_flag fftw_threads_once;
  std::call_once(fftw_threads_once, [] { fftw_init_threads(); });
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  SqReport rep;
  if (set.size() == 0 || points.size() == 0) {
    if (report) *report = rep;
    return std::vector<double>(set.size(), 0.0);
  }
  check_memory(set, points.size(), options);
  std::size_t outside = 0;  // values not in [0, 1), NaN included
  double s_lo = 0, s_hi = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : outside) reduction(min : s_lo) \
    reduction(max : s_hi)
  for (std::size_t i = 0; i < points.s.size(); ++i) {
    const double v = points.s[i];
    outside += !(v >= 0 && v < 1);
    s_lo = std::min(s_lo, v);
    s_hi = std::max(s_hi, v);
  }
  if (outside)
    throw InputError(fmt::format("{} fractional coordinates lie outside [0, 1) or are NaN (range "
                                 "{} .. {}); wrap them first (fractional_points in core/qvectors "
                                 "does)", outside, s_lo, s_hi));
  double s_bound = options.s_bound_guess;
  PassResult res;
  for (;;) {
    rep.kernel = kernel_for_pass(set, points.size(), options, s_bound, &rep.eps_kernel);
    rep.s_bound = s_bound;
    res = run_pass(points, set, rep.kernel, threads, rep);
    ++rep.passes;
    // S_b bounds |F|^2 / N at the aliased wavevectors beyond the grid. In a disordered system
    // single-vector S values are exponentially distributed about S(q): the largest of M is about
    // S(q) (ln M + gamma), e.g. ~40 for 1e6 vectors near a packing's primary peak, while the far
    // images average S ~ 1, so S_b = 4 holds. Coherent order shows itself as a maximum far above
    // that: a configuration replicated m times has S = m S_0 on its coarse lattice, images
    // included, so S_b ~ S_max / (ln M + 3); a crystal has Bragg peaks S ~ N f^2 (S_max > N/100)
    // and images as large, so S_b = S_max. Either way the plan repeats once with that S_b.
    // (Without this a 2500-fold replicated packing missed tol by up to 5x, caught by the spot
    // check of `jampack sq`.)
    const double n = static_cast<double>(points.size());
    const double typical_max = std::log(static_cast<double>(set.size())) + 3.0;
    const double needed = res.s_max > 0.01 * n ? res.s_max : res.s_max / typical_max;
    if (needed <= s_bound || rep.passes == 2) break;
    s_bound = needed;
  }
  rep.s_max_found = res.s_max;
  rep.predicted_error = 2 * std::sqrt(res.s_max * rep.s_bound) * rep.eps_kernel +
                        rep.s_bound * rep.eps_kernel * rep.eps_kernel;
  // Rounding floor, two parts. (1) F carries a relative rounding error of about
  // eps_mach (dims w + log2 cells) (spreading sums of w^dims terms, FFT depth): 2 S_max eps (...)
  // (measured 1.6e-11 for a 512-site crystal, S = 512, w = 16; this term gives 1.6e-11).
  // (2) The FFT's absolute error scales with the whole grid, dominated by G(0) ~ N, not with
  // |F(h)| ~ sqrt(N S): about eps sqrt(N S_max log2 cells) in S. Measured 1.9e-13 at N = 1e5 and
  // 1.3e-12 at N = 1e6 (random points, w = 15); the term below, with a factor 4 for margin, gives
  // 2.5e-12 and 3.1e-11. A tol below the sum is refused.
  double cells = 1;
  for (long n : rep.grid) cells *= static_cast<double>(n);
  const double eps = std::numeric_limits<double>::epsilon();
  rep.rounding_floor =
      2 * eps *
      (res.s_max * (set.dims * rep.kernel.width + std::log2(cells)) +
       4 * std::sqrt(res.s_max * static_cast<double>(points.size()) * std::log2(cells)));
  rep.predicted_error += rep.rounding_floor;
  if (rep.rounding_floor > options.tol)
    throw NumericalError(fmt::format(
        "tol = {:.3g} is below the double-precision rounding floor {:.2g} of the fast method for "
        "this input (largest S = {:.4g}); use a larger --tol or --method reference",
        options.tol, rep.rounding_floor, res.s_max));
  if (report) *report = rep;
  return std::move(res.S);
}

}  // namespace jampack::fast
