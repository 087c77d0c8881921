#include "analysis/rdf.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>

#include "compare/coord_compare.hpp"
#include "core/errors.hpp"
#include "core/memory.hpp"
#include "core/window_counts.hpp"
#include "fast/rdf.hpp"
#include "reference/rdf.hpp"

namespace jampack::analysis {

RDF::RDF(RdfParams p) : params_(p) {
  if (!std::isfinite(params_.r_max) || params_.r_max < 0)
    throw InputError(fmt::format("g(r): r_max = {}: expected a finite length > 0 (or 0 for the default)", params_.r_max));
  if (!std::isfinite(params_.dr) || params_.dr < 0)
    throw InputError(fmt::format("g(r): dr = {}: expected a finite length > 0 (or 0 for r_max / 500)", params_.dr));
  if (params_.threads < 0)
    throw InputError(fmt::format("g(r): threads = {}: expected >= 1, or 0 for all", params_.threads));
}

RdfResult RDF::compute(const Snapshot& s, const std::string& source) const {
  const RdfParams& a = params_;
  const int threads = threads_or_all(a.threads);
  RdfResult res;
  res.n = s.particles.size();
  if (res.n < 2) throw InputError(fmt::format("{}: {} particle(s); g(r) needs at least 2", source, res.n));
  // Defaults: r_max = 10 length units or just below half the smallest width; dr = r_max / 500.
  const double w_min = s.box.perpendicular_widths().minCoeff();
  const double r_max = a.r_max > 0 ? a.r_max : std::min(10.0, 0.49 * w_min);
  res.dr = a.dr > 0 ? a.dr : r_max / 500;
  const auto n_bins = static_cast<std::size_t>(std::llround(r_max / res.dr));
  if (n_bins < 1 || n_bins > 100000000)
    throw ParameterError(fmt::format("g(r): r_max {} / dr {} gives {} bins; expected 1 to 1e8", r_max, res.dr, n_bins));
  // r_max between 1e-6 of the smallest width (below it the bins fall under the positions' rounding)
  // and half that width (a pair's minimum image is unique only below it).
  res.r_max = static_cast<double>(n_bins) * res.dr;
  if (!(res.r_max >= 1e-6 * w_min))
    throw ParameterError(fmt::format("g(r): r_max {}: expected at least 1e-6 of the box's smallest perpendicular width "
                                     "{:.6g}, i.e. >= {:.3g}", r_max, w_min, 1e-6 * w_min));
  if (!(res.r_max < 0.5 * w_min * (1 - 1e-9)))
    throw InputError(fmt::format("r_max {} reaches half the smallest perpendicular width of {} ({:.6g} / 2 = "
                                 "{:.6g}): a pair's minimum image is not unique beyond it; expected a smaller "
                                 "r_max or a larger packing (make_sq_input replicate)",
                                 res.r_max, source, w_min, 0.5 * w_min));
  if (!(s.periodic[0] && s.periodic[1] && s.periodic[2]))
    check_window_radii(s.box, s.periodic, {res.r_max}, source);  // its message for a bed open in z

  const auto t0 = std::chrono::steady_clock::now();
  res.histogram = a.method == Method::fast ? fast::pair_histogram(s.box, s.particles, res.dr, n_bins, threads)
                                           : reference::pair_histogram(s.box, s.particles, res.dr, n_bins, threads);
  res.seconds_histogram = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.gate = "reference kernel: no check needed";
  if (a.method == Method::fast && a.check > 0) {
    const std::size_t m = compare::check_pair_histogram(s.box, s.particles, res.dr, n_bins, a.check, threads);
    res.gate = fmt::format("gate: fast and reference histograms identical on {} of the particles", m);
  } else if (a.method == Method::fast) {
    res.gate = fmt::format("gate skipped ({} 0)", a.check_name);
  }
  res.g = radial_distribution(res.histogram, res.n, s.box);
  res.volume = s.box.volume();
  res.r.resize(n_bins);
  for (std::size_t k = 0; k < n_bins; ++k) res.r[k] = (static_cast<double>(k) + 0.5) * res.dr;
  return res;
}

}  // namespace jampack::analysis
