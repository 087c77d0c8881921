#include "fast/es_kernel.hpp"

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

}  // namespace jampack::fast
