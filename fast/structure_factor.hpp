// Fast static structure factor: a type-1 non-uniform FFT on the fractional grid.
//
// Because q.r = 2 pi (h s1 + k s2 + l s3) (core/box.hpp), F(h,k,l) = sum_j exp(-2 pi i h.s_j) is a
// Fourier series in the fractional coordinates: a triclinic box needs nothing special. The plan
//   1. spreads each point (unit strength, so the fine grid is real) with the ES kernel
//      (fast/es_kernel.hpp) onto a fine grid of n_i >= sigma (2 M_i + 1) cells per axis
//      (sigma = 2, or 3 where that plan is cheaper: kernel_for_pass in nufft_plan.cpp),
//   2. takes a real-to-complex FFT (FFTW, threads),
//   3. divides mode (h,k,l) by phi_hat(h/n1) phi_hat(k/n2) phi_hat(l/n3) (deconvolution),
//   4. returns S = |F|^2 / N for every vector of the set.
// The only approximation is aliasing: G(h) = sum_p phi_hat((h + p n)/n) F(h + p n); the images
// p != 0 are suppressed by the kernel to a relative level eps_k (FINUFFT's tolerance).
//
// Error control. --tol bounds the ABSOLUTE error of each S value. With |F(q)|^2 <= N S_b at the
// aliased wavevectors, the aliasing error is |dF| <~ eps_k sqrt(N S_b), hence
//   |dS| <= (2 |F| |dF| + |dF|^2) / N <~ 2 sqrt(S S_b) eps_k + S_b eps_k^2.
// The plan sets eps_k = tol / (2 S_b kappa) with a margin kappa for the gap between FINUFFT's
// l2-average eps and the worst single mode (see kernel_for). S_b = 4 for disordered inputs, whose
// far images average S ~ 1; a replicated configuration or a crystal shows coherent peaks far
// above the largest of M exponential values, S_max >> 4 (ln M + 3), and the plan repeats with
// S_b = S_max / (ln M + 3), or S_max itself when S_max > N/100 (Bragg peaks). Note the low-S
// end: an absolute tol at S ~ 2e-3 is a relative error tol/S there (analysis-methods.md §2).
// The gate (compare/sq_compare.hpp) measures the actual error against the direct sum.
//
// Folding: with fold M the points are replaced by (M s) mod 1 and mode h of the small grid is
// F(M h); QVectorSet with fold M lists exactly those vectors.
//
// Determinism: points are sorted into slabs along the last axis; slabs of one parity are spread
// in parallel (they never touch the same cell), the two parities one after the other, so every
// cell receives its contributions in the same order for any thread count. FFTW plans with
// FFTW_ESTIMATE (no timing-dependent plan choice).
//
// Twin: reference/structure_factor.hpp (direct sum). Gate: compare/sq_compare.hpp.
#pragma once
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "core/qvectors.hpp"
#include "fast/es_kernel.hpp"

namespace jampack::fast {

struct SqOptions {
  double tol = 1e-6;          // absolute error bound on each S value
  double upsampling = 0;      // fine grid / modes: 0 = automatic (2 or 3, see upsampling_for),
                              // or a fixed factor > 1 (1.25: less memory, w larger)
  int threads = 0;            // 0: OpenMP's default
  double memory_limit_gb = 0; // 0: 90% of MemAvailable
  double s_bound_guess = 4.0; // assumed max S at aliased wavevectors in the first pass
};

struct SqReport {
  EsKernel kernel;
  int kernel_degree = 0;     // degree of the spreader's piecewise polynomial (EsPolynomial)
  std::array<long, 3> grid{1, 1, 1};    // fine grid n1, n2, n3 (n3 = 1 in 2D)
  std::array<long, 3> modes{0, 0, 0};   // M_i: reduced indices |h_i| <= M_i
  double eps_kernel = 0;
  double s_bound = 0;        // S_b used in the final pass
  double s_max_found = 0;    // largest S in the output
  double predicted_error = 0;  // 2 sqrt(S_max S_b) eps_k + S_b eps_k^2 + rounding_floor
  double rounding_floor = 0;   // double-precision floor (see structure_factor.cpp); tol below it is refused
  int passes = 0;
  std::size_t bytes = 0;     // peak bytes the plan allocated
  double seconds_sort = 0, seconds_spread = 0, seconds_fft = 0, seconds_deconvolve = 0;
  std::string summary() const;  // one line for logs and CSV provenance
};

// Bytes the fast method needs for `n_points` points on this set (grid + sorted copies).
std::size_t estimate_bytes(const QVectorSet& set, std::size_t n_points, const SqOptions& options);

// Throws ResourceError (with suggestions) if estimate_bytes exceeds the memory limit.
void check_memory(const QVectorSet& set, std::size_t n_points, const SqOptions& options);

// S for every vector of `set`. `report`, if given, receives the parameters and timings.
std::vector<double> structure_factor(const FractionalPoints& points, const QVectorSet& set,
                                     const SqOptions& options, SqReport* report = nullptr);

}  // namespace jampack::fast
