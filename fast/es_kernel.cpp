#include "fast/es_kernel.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <gsl/gsl_integration.h>
#include <numbers>

#include "core/errors.hpp"

namespace jampack::fast {

EsKernel EsKernel::for_tolerance(double eps, double upsampling) {
  if (!(eps > 0 && eps < 1))
    throw InputError(fmt::format("kernel tolerance {} must lie in (0, 1)", eps));
  if (!(upsampling > 1 && upsampling <= 4))
    throw InputError(fmt::format("upsampling factor {} must lie in (1, 4]; 2 and 1.25 are usual",
                                 upsampling));
  EsKernel k;
  k.upsampling = upsampling;
  int w;
  if (upsampling == 2.0) {
    w = static_cast<int>(std::ceil(-std::log10(eps / 10.0)));
  } else {
    w = static_cast<int>(
        std::ceil(-std::log(eps) / (std::numbers::pi * std::sqrt(1 - 1 / upsampling))));
  }
  w = std::max(w, 2);
  if (w > max_width) {
    const double floor_eps =
        upsampling == 2.0 ? std::pow(10.0, -(max_width - 1))
                          : std::exp(-max_width * std::numbers::pi * std::sqrt(1 - 1 / upsampling));
    throw NumericalError(fmt::format(
        "requested kernel accuracy {:.3g} is below what a width-{} ES kernel reaches at upsampling "
        "{} (about {:.1g}); use upsampling 2, a looser tolerance, or --method reference",
        eps, max_width, upsampling, floor_eps));
  }
  return with_width(w, upsampling);
}

EsKernel EsKernel::with_width(int w, double upsampling) {
  if (w < 2 || w > max_width)
    throw NumericalError(fmt::format("kernel width {} outside [2, {}]", w, max_width));
  EsKernel k;
  k.upsampling = upsampling;
  k.width = w;
  if (upsampling == 2.0) {
    double f = 2.30;
    if (w == 2) f = 2.20;
    else if (w == 3) f = 2.26;
    else if (w == 4) f = 2.38;
    k.beta = f * w;
  } else {
    k.beta = 0.97 * std::numbers::pi * (1 - 1 / (2 * upsampling)) * w;
  }
  return k;
}

double EsKernel::value(double t) const {
  const double x = 2 * t / width;
  const double r = 1 - x * x;
  if (r < 0) return 0.0;
  return std::exp(beta * (std::sqrt(r) - 1));
}

double EsKernel::fourier(double xi) const {
  // Substituting t = (w/2) sin(theta) removes the square-root edge: sqrt(1 - x^2) = cos(theta),
  //   phi_hat(xi) = w int_0^{pi/2} exp(beta (cos(theta) - 1)) cos(pi xi w sin(theta)) cos(theta) dtheta,
  // an analytic integrand on which Gauss-Legendre converges exponentially.
  if (nodes_.empty()) {
    // 64 nodes: one of GSL's tabulated rules (its computed rules for other n are accurate only
    // to ~1e-9); for w <= 16 the theta integrand is resolved to rounding level by 30 nodes.
    const int n = 64;
    gsl_integration_glfixed_table* table = gsl_integration_glfixed_table_alloc(n);
    nodes_.resize(n);
    weights_.resize(n);
    for (int i = 0; i < n; ++i)
      gsl_integration_glfixed_point(0.0, 0.5 * std::numbers::pi, i, &nodes_[i], &weights_[i],
                                    table);
    gsl_integration_glfixed_table_free(table);
  }
  double sum = 0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const double th = nodes_[i];
    sum += weights_[i] * std::exp(beta * (std::cos(th) - 1)) *
           std::cos(std::numbers::pi * xi * width * std::sin(th)) * std::cos(th);
  }
  return width * sum;
}

EsPolynomial EsPolynomial::fit(const EsKernel& kernel) {
  const int w = kernel.width;
  const double tolerance_edge = 2 * std::exp(-kernel.beta);
  const double tolerance_interior = std::max(0.1 * std::exp(-kernel.beta), 1e-14);
  constexpr int samples = 1000;  // error check points per interval, z = 0 .. 1
  for (int degree = 2; degree <= w + 12; ++degree) {
    EsPolynomial p;
    p.width = w;
    p.degree = degree;
    p.coefficients.assign(static_cast<std::size_t>((degree + 1) * w), 0.0);
    const int m = 4 * (degree + 1);
    Eigen::MatrixXd vandermonde(m, degree + 1);
    Eigen::VectorXd node(m);
    for (int i = 0; i < m; ++i) {
      node(i) = std::cos(std::numbers::pi * (i + 0.5) / m);  // y, Chebyshev points of [-1, 1]
      double power = 1;
      for (int d = 0; d <= degree; ++d, power *= node(i)) vandermonde(i, d) = power;
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(vandermonde);
    for (int c = 0; c < w; ++c) {
      Eigen::VectorXd target(m);
      for (int i = 0; i < m; ++i) target(i) = kernel.value(0.5 * (node(i) + 1) + c - 0.5 * w);
      const Eigen::VectorXd a = qr.solve(target);
      for (int d = 0; d <= degree; ++d) p.coefficients[static_cast<std::size_t>(d * w + c)] = a(d);
    }
    for (int c = 0; c < w; ++c) {
      double worst = 0;
      for (int i = 0; i <= samples; ++i) {
        const double z = static_cast<double>(i) / samples;
        worst = std::max(worst, std::abs(p.piece(c, 2 * z - 1) - kernel.value(z + c - 0.5 * w)));
      }
      double& slot = (c == 0 || c == w - 1) ? p.error_edge : p.error_interior;
      slot = std::max(slot, worst);
    }
    if (p.error_edge <= tolerance_edge && p.error_interior <= tolerance_interior) return p;
  }
  throw NumericalError(fmt::format(
      "no polynomial of degree <= {} fits the width-{} ES kernel (beta {:.4g}) to {:.2g}", w + 12, w,
      kernel.beta, tolerance_interior));
}

double EsPolynomial::value(double t) const {
  // Interval c holds t in [c - w/2, c + 1 - w/2); the last one includes its right end.
  const double shifted = t + 0.5 * width;
  if (!(shifted >= 0 && shifted <= width)) return 0.0;
  const int c = std::min(static_cast<int>(shifted), width - 1);
  return piece(c, 2 * (shifted - c) - 1);
}

double EsPolynomial::piece(int c, double y) const {
  double acc = coefficients[static_cast<std::size_t>(degree * width + c)];
  for (int d = degree - 1; d >= 0; --d) acc = acc * y + coefficients[static_cast<std::size_t>(d * width + c)];
  return acc;
}

double EsPolynomial::aliasing_error(double upsampling) const {
  // eps(xi, x) = sum_m P(m - x) exp(-2 pi i xi (m - x)) / P_hat(xi) - 1 for a point at offset x
  // in [0, 1) from a grid cell and a mode xi = h / n: the relative error of its contribution to
  // F(h) after spreading, FFT and deconvolution. Its mean over x is exactly 0 (the p = 0 Poisson
  // term), its mean square the sum of the aliased images' weights |P_hat(xi + p) / P_hat(xi)|^2.
  // Max over 17 modes spanning [0, 1 / (2 sigma)] of the rms over 64 offsets.
  const int n_modes = 16, n_offsets = 64;
  double worst = 0;
  for (int j = 0; j <= n_modes; ++j) {
    const double xi = j / (2.0 * upsampling * n_modes);
    const double p_hat = fourier(xi);
    double sum_sq = 0;
    for (int k = 0; k < n_offsets; ++k) {
      const double x = (k + 0.5) / n_offsets;
      double re = 0, im = 0;
      for (int m = -width; m <= width; ++m) {
        const double t = m - x;
        const double v = value(t);
        re += v * std::cos(2 * std::numbers::pi * xi * t);
        im -= v * std::sin(2 * std::numbers::pi * xi * t);
      }
      re = re / p_hat - 1;
      im = im / p_hat;
      sum_sq += re * re + im * im;
    }
    worst = std::max(worst, std::sqrt(sum_sq / n_offsets));
  }
  return worst;
}

double EsPolynomial::fourier(double xi) const {
  // int P(t) cos(2 pi xi t) dt over the w unit intervals, t = c - w/2 + (y + 1)/2, dt = dy / 2.
  // The integrand is a degree-D polynomial times a cosine whose argument changes by at most pi per
  // interval (|xi| <= 1/2 on the grid): 32 Gauss-Legendre nodes are exact to rounding.
  const int n = 32;  // a tabulated GSL rule
  gsl_integration_glfixed_table* table = gsl_integration_glfixed_table_alloc(n);
  double sum = 0;
  for (int c = 0; c < width; ++c) {
    for (int i = 0; i < n; ++i) {
      double y, weight;
      gsl_integration_glfixed_point(-1.0, 1.0, i, &y, &weight, table);
      const double acc = piece(c, y);
      const double t = c - 0.5 * width + 0.5 * (y + 1);
      sum += 0.5 * weight * acc * std::cos(2 * std::numbers::pi * xi * t);
    }
  }
  gsl_integration_glfixed_table_free(table);
  return sum;
}

}  // namespace jampack::fast
