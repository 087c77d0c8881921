#include "fast/structure_factor.hpp"

#include <fftw3.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "core/memory.hpp"
#include "fast/nufft_deconvolve.hpp"
#include "fast/nufft_fft.hpp"
#include "fast/nufft_grid.hpp"
#include "fast/nufft_plan.hpp"
#include "fast/nufft_sort.hpp"
#include "fast/nufft_spread.hpp"

// The driver: plan (fast/nufft_plan), set points (nufft_sort), spread (nufft_spread), FFT
// (nufft_fft), deconvolve (nufft_deconvolve), and the repeat with a larger image bound for
// coherent inputs.
namespace jampack::fast {
namespace {

using namespace nufft;


using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One pass of the NUFFT with kernel `kernel`: sort, spread, FFT, deconvolve.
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
  fft_in_place(G, g, threads);
  rep.seconds_fft += seconds_since(t0);

  t0 = Clock::now();
  PassResult res = deconvolve(G, g, set, poly, n);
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

