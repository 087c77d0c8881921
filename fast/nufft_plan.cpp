#include "fast/nufft_plan.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <mutex>
#include <tuple>

#include "core/errors.hpp"
#include "core/memory.hpp"
#include "fast/nufft_grid.hpp"

namespace jampack::fast {
namespace nufft {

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

double memory_limit_bytes(const SqOptions& o) {
  return o.memory_limit_gb > 0 ? o.memory_limit_gb * 1e9 : available_memory_bytes();
}

}  // namespace nufft

using namespace nufft;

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
// cells)) for uniform points), B = buffer cells per bin (zeroed, added to the grid); FFT 1.1 per
// cell and log2(cells). The coefficients are a non-negative least-squares fit to bench_spread runs
// (N = 1e6 random, q_max 0.7-2, tol 1e-3 / 1e-6 / 1e-9, upsampling 2 and 3: the fit and its
// residuals are in BENCHMARKS.md). Only the ratio between two plans matters.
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

}  // namespace jampack::fast
