// Error against run time for the fast S(q): for each system size and tolerance, the max and rms
// deviation from the direct sum and the wall time of both methods.
//
// Systems: uniform random points at rho = 1.2 in a cubic box (S ~ 1 at all q: the aliasing
// images carry their typical weight), all vectors with |q| <= q_max. The direct sum is computed
// once per size, over every vector when N * vectors <= full_limit, otherwise over a fixed-seed
// subset of `subset` vectors; its full cost is then extrapolated (t_ref_all).
#pragma once
#include <string>
#include <vector>

namespace jampack::compare {

struct SweepRow {
  std::size_t n = 0, vectors = 0, compared = 0;
  double tol = 0, upsampling = 0;  // requested; 0 = automatic (fast::SqOptions)
  double sigma = 0;                // the upsampling the plan used
  int width = 0;
  double max_error = 0, rms_error = 0;
  double t_fast = 0, t_ref_compared = 0, t_ref_all = 0;
};

struct SweepOptions {
  std::vector<std::size_t> sizes{10000, 100000, 1000000};
  std::vector<double> tols{1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12};
  std::vector<double> upsamplings{0.0, 2.0, 1.25};  // 0: automatic (2 or 3)
  double q_max = 4.0;
  double full_limit = 2e9;   // N * vectors above which the reference uses a subset
  std::size_t subset = 1000;
  int repeats = 3;           // fast timings: median of this many runs
};

// Rows in order of (size, upsampling, tol); tolerances the kernel cannot reach are skipped with
// a note in `notes`.
std::vector<SweepRow> run_error_sweep(const SweepOptions& options, std::vector<std::string>* notes);

std::string sweep_csv_header();
std::string sweep_csv_row(const SweepRow& r);

}  // namespace jampack::compare
