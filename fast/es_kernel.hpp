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
#include <bit>
#include <cstdint>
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

// exp(y) for -708 < y <= 0 with only arithmetic, so the spreader's kernel loop vectorises
// (std::exp is a library call per value). y = n ln2 + r with |r| <= ln2/2 (Cody-Waite split of
// ln2), e^r by its Taylor series to r^13 (truncation < 2e-16 relative), times 2^n through the
// exponent bits. Agrees with std::exp to a few ulp (tests/test_structure_factor.cpp).
// The spreader evaluates the kernel with it; y = beta (sqrt(1 - x^2) - 1) lies in [-beta, 0]..
inline double exp_nonpositive(double y) {
  constexpr double log2e = 1.4426950408889634, ln2_hi = 0.693147180369123816490,
                   ln2_lo = 1.90821492927058770002e-10, round_magic = 6755399441055744.0;  // 1.5*2^52
  const double nd = y * log2e + round_magic;
  const double n = nd - round_magic;  // round to nearest
  const double r = (y - n * ln2_hi) - n * ln2_lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  const std::int64_t bits = (static_cast<std::int64_t>(n) + 1023) << 52;
  return p * std::bit_cast<double>(bits);
}

}  // namespace jampack::fast
