#include "analysis/coordination.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "compare/coord_compare.hpp"
#include "core/errors.hpp"
#include "core/memory.hpp"
#include "fast/window_counts.hpp"
#include "reference/window_counts.hpp"

namespace jampack::analysis {

Coordination::Coordination(CoordinationParams p) : params_(std::move(p)) {
  if (params_.W.empty()) throw InputError("coordination: no window diameter W given; e.g. 8, 16, 32");
  for (std::size_t k = 0; k < params_.W.size(); ++k) {
    const double w = params_.W[k];
    if (!std::isfinite(w) || !(w > 0))
      throw InputError(fmt::format("coordination: window diameter W = {}: expected a finite number > 0 (in sigma)", w));
    if (std::find(params_.W.begin(), params_.W.begin() + static_cast<long>(k), w) != params_.W.begin() + static_cast<long>(k))
      throw InputError(fmt::format("coordination: window diameter W = {} is given twice; expected each once", w));
  }
  if (!std::isfinite(params_.sigma) || params_.sigma < 0)
    throw InputError(fmt::format("coordination: sigma = {}: expected a finite length > 0 (or 0 for the mean diameter)", params_.sigma));
  if (!std::isfinite(params_.phi) || params_.phi < 0 || params_.phi > 1)
    throw InputError(fmt::format("coordination: phi = {}: expected a packing fraction in (0, 1] (or 0 to measure it)", params_.phi));
  if (params_.slab && !(std::isfinite(params_.slab->first) && std::isfinite(params_.slab->second) &&
                        params_.slab->first < params_.slab->second))
    throw InputError(fmt::format("coordination: slab {:g}:{:g}: expected z0 < z1, both finite", params_.slab->first,
                                 params_.slab->second));
  if (params_.threads < 0)
    throw InputError(fmt::format("coordination: threads = {}: expected >= 1, or 0 for all", params_.threads));
}

CoordinationResult Coordination::compute(const Snapshot& s, const std::string& source) const {
  const CoordinationParams& a = params_;
  const int threads = threads_or_all(a.threads);
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  if (n < 2) throw InputError(fmt::format("{}: {} particle(s); window counts need at least 2", source, n));
  CoordinationResult r;
  r.self = a.count_self;
  // sigma: the mean diameter unless given; phi: of the packing, or of the slab's centres.
  r.sigma = a.sigma;
  if (r.sigma == 0) {
    if (!p.has_radius())
      throw InputError(fmt::format("{}: the file has no radii; give the diameter unit sigma", source));
    for (double rad : p.radius) r.sigma += 2 * rad;
    r.sigma /= static_cast<double>(n);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!a.slab || (p.position[3 * i + 2] >= a.slab->first && p.position[3 * i + 2] < a.slab->second)) r.rows.push_back(i);
  if (r.rows.empty())
    throw InputError(fmt::format("{}: no particle centre in the slab {}", source,
                                 a.slab_label.empty() ? fmt::format("{}:{}", a.slab->first, a.slab->second) : a.slab_label));
  r.open_z = !s.periodic[2];
  if (r.open_z && !a.slab && a.phi == 0)
    throw ParameterError(fmt::format("{}: the box is open in z (a bed): its volume is not the packing's; give the slab "
                                     "to normalise by (z0 <= z < z1, e.g. 48:52 as the paper) or the packing fraction phi",
                                     source));
  r.phi = a.phi;
  if (r.phi == 0) {
    if (!p.has_radius())
      throw InputError(fmt::format("{}: the file has no radii; give the packing fraction phi", source));
    double volume = 0;
    for (std::size_t i : r.rows) volume += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3);
    const double region = a.slab ? s.box.lx() * s.box.ly() * (a.slab->second - a.slab->first) : s.box.volume();
    r.phi = volume / region;
  }
  std::vector<double> radii;
  for (double w : a.W) radii.push_back(0.5 * w * r.sigma);
  // A bed open in z is counted in a box whose z period leaves no image within reach.
  const Box box = r.open_z ? box_for_open_z(s.box, s.periodic, p, *std::max_element(radii.begin(), radii.end()), source)
                           : s.box;
  check_window_radii(box, r.open_z ? std::array<bool, 3>{true, true, true} : s.periodic, radii, source);

  const auto t0 = std::chrono::steady_clock::now();
  r.counts = a.method == Method::fast ? fast::window_counts(box, p, radii, threads)
                                      : reference::window_counts(box, p, radii, threads);
  r.seconds_count = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.gate = "reference kernel: no check needed";
  if (a.method == Method::fast && a.check > 0) {
    const auto t1 = std::chrono::steady_clock::now();
    const compare::CoordComparison c = compare::check_window_counts(box, p, r.counts, a.check, threads);
    r.seconds_check = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    r.gate = fmt::format("gate: the reference recounted {} particles against all {}: identical", c.queries, n);
  } else if (a.method == Method::fast) {
    r.gate = fmt::format("gate skipped ({} 0)", a.check_name);
  }

  // Per window: c over the rows, its mean, standard deviation and fraction outside +-1 %.
  const double self = a.count_self ? 1.0 : 0.0;
  r.c.assign(a.W.size(), std::vector<double>(r.rows.size()));
  for (std::size_t k = 0; k < a.W.size(); ++k) {
    const double norm = r.phi * a.W[k] * a.W[k] * a.W[k];
    double sum = 0, outside = 0;
    for (std::size_t row = 0; row < r.rows.size(); ++row) {
      r.c[k][row] = (r.counts.count[k][r.rows[row]] + self) / norm;
      sum += r.c[k][row];
      outside += std::fabs(r.c[k][row] - 1) > 0.01;
    }
    const double m = sum / r.rows.size();
    double squares = 0;  // two passes: the deviations are small against the mean
    for (const double x : r.c[k]) squares += (x - m) * (x - m);
    r.statistics.push_back({m, std::sqrt(squares / r.rows.size()), outside / r.rows.size()});
  }
  return r;
}

Snapshot coordination_snapshot(const Snapshot& s, const CoordinationResult& res, const std::vector<double>& W) {
  const Particles& p = s.particles;
  const std::vector<std::size_t>& rows = res.rows;
  Snapshot out;
  out.box = s.box;
  out.periodic = s.periodic;
  out.step = s.step;
  out.time = s.time;
  Particles& q = out.particles;
  q.resize(rows.size());
  if (p.has_radius()) q.radius.resize(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    q.id[r] = p.id[rows[r]];
    q.type[r] = p.type[rows[r]];
    for (int c = 0; c < 3; ++c) q.position[3 * r + c] = p.position[3 * rows[r] + c];
    if (p.has_radius()) q.radius[r] = p.radius[rows[r]];
  }
  for (std::size_t k = 0; k < W.size(); ++k) {
    ParticleProperty nk{fmt::format("n_W{}", W[k]), true, {}}, ck{fmt::format("c_W{}", W[k]), false, res.c[k]};
    for (std::size_t r = 0; r < rows.size(); ++r) nk.values.push_back(res.n(k, r));
    out.properties.push_back(std::move(nk));
    out.properties.push_back(std::move(ck));
  }
  return out;
}

}  // namespace jampack::analysis
