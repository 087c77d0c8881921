#include "fast/nufft_spread.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <utility>

#include "core/errors.hpp"

namespace jampack::fast::nufft {
namespace {

// 8 doubles as one GCC/Clang vector: one AVX-512 register (two AVX2 or four SSE registers where the
// CPU has no AVX-512: the compiler splits it). may_alias: they are loaded from and stored to
// double arrays; Vec8Unaligned for loads at any double's address.
typedef double Vec8 __attribute__((vector_size(64), may_alias));
typedef double Vec8Unaligned __attribute__((vector_size(64), may_alias, aligned(8)));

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

template <int W>
Spreader spreader_for(int fitted_degree) {
  constexpr int d2 = spread_degree_sigma2(W), d3 = spread_degree_sigma3(W);
  constexpr int lo = d2 < d3 ? d2 : d3, hi = d2 < d3 ? d3 : d2;
  if (fitted_degree <= lo) return {&spread_bins<W, lo>, lo};
  if constexpr (hi != lo)
    if (fitted_degree <= hi) return {&spread_bins<W, hi>, hi};
  return {&spread_bins<W, max_spread_degree>, max_spread_degree};
}


}  // namespace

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

}  // namespace jampack::fast::nufft
