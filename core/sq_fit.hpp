// Low-q analysis of a binned S(q) (the CSV of `jampack sq`: q_mean,S_mean,S_sem,n_vectors).
//   * fit_linear: weighted least squares S = A + B q over the bins with q_min <= q_mean <= q_max,
//     weights 1 / S_sem^2 (GSL gsl_fit_wlinear): A, B, their standard errors and covariance from
//     the weights (absolute errors), chi^2 per degree of freedom (n - 2). The paper finds
//     A ~ 0.002 for frictionless packings. Bins of one independent vector have no standard error
//     (S_sem = 0) and are left out, counted in `skipped`.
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

// {"A": ..., ...}: the contract keys A, A_err, B, B_err, cov_AB, chi2_dof, q_min, q_max, n_bins,
// n_vectors, then skipped_bins and the provenance.
std::string fit_json(const LinearFit& fit, const Provenance& provenance);

}  // namespace jampack
