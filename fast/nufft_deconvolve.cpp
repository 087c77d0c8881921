#include "fast/nufft_deconvolve.hpp"

#include <array>
#include <complex>

namespace jampack::fast::nufft {

PassResult deconvolve(const double* G, const GridShape& g, const QVectorSet& set,
                      const EsPolynomial& poly, std::size_t n_points) {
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
  const double inv_n = n_points ? 1.0 / static_cast<double>(n_points) : 0.0;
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
  return res;
}

}  // namespace jampack::fast::nufft
