// The "exponential of semicircle" (ES) spreading kernel of FINUFFT (Barnett, Magland,
// af Klinteberg, SIAM J. Sci. Comput. 41, C479 (2019)), in fine-grid units t:
//
//   phi(t) = exp(beta (sqrt(1 - (2t/w)^2) - 1))   for |t| < w/2,   0 otherwise.
//
// Width w and shape beta follow FINUFFT v2.3 `setup_spreader` for a target accuracy eps of the
// type-1 transform (relative l2 over the modes):
//   upsampling 2:  w = ceil(log10(1/eps)) + 1, beta = 2.30 w (2.20 w at w = 2, 2.26 w at 3, 2.38 w at 4)
//   other sigma:   w = ceil(-ln(eps) / (pi sqrt(1 - 1/sigma))), beta = 0.97 pi (1 - 1/(2 sigma)) w
// w is capped at 16. The continuous Fourier transform used for deconvolution,
//   phi_hat(xi) = int phi(t) exp(-2 pi i xi t) dt = 2 int_0^{w/2} phi(t) cos(2 pi xi t) dt,
// is computed by Gauss-Legendre quadrature (GSL) in the variable t = (w/2) sin(theta), where the
// integrand is analytic; its relative error is at rounding level (checked in tests).
#pragma once
#include <vector>

namespace jampack::fast {

struct EsKernel {
  int width = 0;          // w, number of grid points the kernel touches per axis
  double beta = 0;        // shape parameter
  double upsampling = 2;  // sigma = fine grid / mode count

  // Smallest width (<= 16) that reaches eps at this upsampling; throws NumericalError naming the
  // achievable floor if eps is below it, InputError if upsampling <= 1 or eps not in (0,1).
  static EsKernel for_tolerance(double eps, double upsampling);
  static constexpr int max_width = 16;

  double value(double t) const;    // phi(t)
  double fourier(double xi) const; // phi_hat(xi)

 private:
  mutable std::vector<double> nodes_, weights_;  // quadrature in theta on [0, pi/2], built on first use
};

}  // namespace jampack::fast
