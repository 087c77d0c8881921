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
  // The kernel of width w with FINUFFT's shape beta at this upsampling (the rule above).
  static EsKernel with_width(int w, double upsampling);
  static constexpr int max_width = 16;

  double value(double t) const;    // phi(t)
  double fourier(double xi) const; // phi_hat(xi)

 private:
  mutable std::vector<double> nodes_, weights_;  // quadrature in theta on [0, pi/2], built on first use
};

// The kernel as the spreader evaluates it: one polynomial per unit interval of its support
// (FINUFFT's "Horner" form, without sqrt or exp in the hot loop). A point at grid coordinate u
// touches cells start + c, c = 0..w-1, start = ceil(u - w/2), with offset z = start - u + w/2
// in [0, 1); its kernel values are
//
//   phi(z + c - w/2) ~= P_c(y) = sum_{d <= D} a[d][c] y^d,    y = 2 z - 1 in [-1, 1],
//
// so one Horner recurrence in y, vectorised over c, gives the whole row. Each P_c is the least-
// squares fit at 4 (D + 1) Chebyshev nodes; D is the smallest degree whose measured error (1000
// points per interval) is at most max(0.1 e^-beta, 1e-14) on the interior intervals and
// 2 e^-beta on the two edge intervals, where the sqrt edge of phi (a jump of e^-beta at |t| = w/2,
// the kernel's own truncation) stops any polynomial near 1.3 e^-beta. The deconvolution divides by
// fourier() of this piecewise polynomial itself, so the fit error leaves the main term of every
// mode exact and only enters the aliased images, at the level of the kernel's own truncation.
struct EsPolynomial {
  int width = 0;
  int degree = 0;
  std::vector<double> coefficients;  // a[d][c] at d * width + c, (degree + 1) * width values
  double error_interior = 0;         // measured max |P_c - phi|, intervals 1..w-2
  double error_edge = 0;             // same on intervals 0 and w-1

  static EsPolynomial fit(const EsKernel& kernel);
  double value(double t) const;     // P at t in grid units (0 for |t| > w/2)
  double piece(int c, double y) const;  // P_c(y), y in [-1, 1]
  double fourier(double xi) const;  // int P(t) cos(2 pi xi t) dt, Gauss-Legendre per interval (exact)
  // Aliasing error of the whole plan for one point, relative to its exact contribution: the rms
  // over the point's offset from the grid of |deconvolved spread mode / exact mode - 1|, at the
  // worst mode |h| / n <= 1 / (2 upsampling). Used to give every upsampling the accuracy of the
  // validated upsampling-2 rule (fast/structure_factor.cpp, kernel_for).
  double aliasing_error(double upsampling) const;
};

}  // namespace jampack::fast
