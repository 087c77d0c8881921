// Low-q analysis of a binned S(q) (the CSV of `jampack sq`: q_mean,S_mean,S_sem,n_vectors).
//   * fit_linear: weighted least squares S = A + B q over the bins with q_min <= q_mean <= q_max,
//     weights 1 / S_sem^2 (GSL gsl_fit_wlinear): A, B, their standard errors and covariance from
//     the weights (absolute errors), chi^2 per degree of freedom (n - 2). The paper finds
//     A ~ 0.002 for frictionless packings. Bins of one independent vector have no standard error
//     (S_sem = 0) and are left out, counted in `skipped`.
//   * find_prepeak: the excess E = S - baseline over a q range, the baseline a linear fit (with its
//     covariance) or another S(q) (a frictionless packing's) interpolated linearly in q; the
//     peak's position and height from the parabola through the largest excess and its two
//     neighbours, the full width at half height from linear interpolation of the crossings, the
//     integrated excess by the trapezoidal rule; every uncertainty from 1000 Monte Carlo draws of
//     the bins (Gaussian, their S_sem and the baseline's error; fixed seed).
#pragma once
#include <string>
#include <vector>

#include "core/binning.hpp"
#include "core/provenance.hpp"

namespace jampack {

// The bins of a binned S(q) CSV; InputError naming the file, line and column of anything else.
std::vector<SqBin> read_binned_sq(const std::string& path);

struct LinearFit {
  double A = 0, A_err = 0, B = 0, B_err = 0, cov_AB = 0, chi2_dof = 0, q_min = 0, q_max = 0;
  std::size_t n_bins = 0, skipped = 0;
  long n_vectors = 0;
};

// InputError naming `where` unless at least 3 bins with a standard error lie in the range.
LinearFit fit_linear(const std::vector<SqBin>& bins, double q_min, double q_max, const std::string& where);

// The baseline of find_prepeak: a line (fit) or a reference S(q) (bins).
struct Baseline {
  std::string description;  // for the output: "fit A + B q (FILE)" or "S(q) of FILE"
  bool is_fit = true;
  LinearFit fit;
  std::vector<SqBin> reference;
};

struct Prepeak {
  double q_peak = 0, q_peak_err = 0, height = 0, height_err = 0, fwhm = 0, fwhm_err = 0, excess = 0,
         excess_err = 0, q_min = 0, q_max = 0;
  std::size_t n_bins = 0;
};

// InputError naming `where` if the range holds fewer than 3 bins, the largest excess sits on an
// edge of the range (no peak inside), the half height is not crossed on both sides, or a bin lies
// outside a reference baseline's q range.
Prepeak find_prepeak(const std::vector<SqBin>& bins, const Baseline& baseline, double q_min, double q_max,
                     const std::string& where);

// The contract keys q_peak, q_peak_err, height, height_err, fwhm, fwhm_err, excess, excess_err,
// q_min, q_max, baseline, then n_bins and the provenance.
std::string prepeak_json(const Prepeak& p, const Baseline& baseline, const Provenance& provenance);

// A LinearFit from the JSON fit_json writes (the keys it needs: A, A_err, B, B_err, cov_AB).
LinearFit read_fit_json(const std::string& path);

// {"A": ..., ...}: the contract keys A, A_err, B, B_err, cov_AB, chi2_dof, q_min, q_max, n_bins,
// n_vectors, then skipped_bins and the provenance.
std::string fit_json(const LinearFit& fit, const Provenance& provenance);

}  // namespace jampack
