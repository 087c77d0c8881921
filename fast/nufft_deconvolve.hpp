// Stage 4 of the NUFFT: deconvolution. Mode (h, k, l) of the transformed grid divided by
// phi_hat(h/n1) phi_hat(k/n2) phi_hat(l/n3), phi_hat the transform of the kernel polynomial the
// spreader used, and S = |F|^2 / N for every vector of the set.
#pragma once
#include <cstddef>
#include <vector>

#include "core/qvectors.hpp"
#include "fast/es_kernel.hpp"
#include "fast/nufft_grid.hpp"

namespace jampack::fast::nufft {

struct PassResult {
  std::vector<double> S;
  double s_max = 0;
};

// S of every vector of `set` from the transformed grid G (FFTW r2c layout), N = n_points.
PassResult deconvolve(const double* G, const GridShape& g, const QVectorSet& set,
                      const EsPolynomial& poly, std::size_t n_points);

}  // namespace jampack::fast::nufft
