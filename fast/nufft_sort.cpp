#include "fast/nufft_sort.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>

#include "core/errors.hpp"

namespace jampack::fast::nufft {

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

}  // namespace jampack::fast::nufft
