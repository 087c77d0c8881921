#include "sim/run_checks.hpp"

#include <algorithm>
#include <tuple>
#include <cmath>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/run_directory.hpp"

namespace jampack::sim {

void check_same_scene(const std::string& written, const Scene& scene, const std::string& what,
                      const std::string& case_file, const std::string& remedy) {
  const std::string now = describe_scene(scene);
  if (written == now) return;
  // The first line that differs, as "was ..., now ...".
  const std::vector<io::DifferingLine> lines = io::differing_lines(written, now);
  const std::string differs =
      lines.empty() ? std::string("the parameter lists differ")
                    : fmt::format("it was run with '{}', {} has '{}'", lines[0].then.value_or("(none)"), case_file,
                                  lines[0].now.value_or("(none)"));
  throw InputError(fmt::format("{}: its springs and forces were computed under another scene ({}); {}", what,
                               differs, remedy));
}

void check_time_step(const Scene& scene, const Particles& p, const std::vector<double>& mass,
                     const std::string& case_file, const std::string& source) {
  if (mass.empty()) return;
  // The fastest mode belongs to the lightest sphere (rates ~ k/m; twisting ~ k/(m R^2)).
  const std::size_t light = static_cast<std::size_t>(std::min_element(mass.begin(), mass.end()) - mass.begin());
  const StabilityLimit lim = scene_stability_limit(scene, mass[light], p.radius[light]);
  if (scene.dt > lim.dt_max)
    throw InputError(fmt::format(
        "{}: [run] dt = {} exceeds the velocity-Verlet stability limit {:.6g} of the {} mode for the "
        "lightest sphere of {} (id {}, mass {:.6g}, radius {:.6g}); expected dt well below it",
        case_file, scene.dt, lim.dt_max, lim.mode, source, p.id[light], mass[light], p.radius[light]));
}

void check_list_fits(std::size_t n, double sphere_volume, double r_max, double width, double skin, bool compress,
                     const std::string& case_file) {
  const double cutoff = 2 * r_max + skin;
  if (width < 2 * cutoff)
    throw InputError(fmt::format(
        "{}: the initial box is {:.6g} wide (smallest perpendicular width), less than twice the neighbour-list "
        "cutoff 2 R_max + skin = {:.6g}; use more spheres or a smaller --skin",
        case_file, width, cutoff));
  if (!compress) return;
  const double dense = std::cbrt(sphere_volume / 0.74);  // a cube at the densest packing
  if (dense < 2 * cutoff) {
    const double n_min = std::ceil(static_cast<double>(n) * std::pow(2 * cutoff / dense, 3));
    throw InputError(fmt::format(
        "{}: {} spheres packed by the compress stage fill a box about {:.3g} wide (a cube at phi = 0.74), less "
        "than twice the neighbour-list cutoff 2 R_max + skin = {:.6g}; use at least {} spheres ([initial] n) or a "
        "smaller --skin",
        case_file, n, dense, cutoff, static_cast<long long>(n_min)));
  }
}

void check_run_feasible(const Protocol& protocol, const Snapshot& first, const std::vector<double>& mass,
                        double skin, bool fast_kernel, double max_overlap, const std::string& case_file) {
  const Particles& p = first.particles;
  const std::size_t n = p.size();
  if (n == 0 && protocol.initial.kind == InitialSpec::Kind::empty) {
    // A pour: the box's lateral widths must hold the list, and dt the lightest sphere it can insert.
    const ParticleParams& pp = protocol.scene.particles;
    const double r_max = 0.5 * pp.diameter * (1 + pp.polydispersity), r_min = 0.5 * pp.diameter * (1 - pp.polydispersity);
    if (fast_kernel) {
      const double cutoff = 2 * r_max + skin, width = std::min(first.box.lx(), first.box.ly());
      if (width < 2 * cutoff)
        throw InputError(fmt::format("{}: [initial] box_xy: the box is {:.6g} wide, less than twice the neighbour-list "
                                     "cutoff 2 R_max + skin = {:.6g}; expected box_xy of at least {:.6g}",
                                     case_file, width, cutoff, 2 * cutoff));
    }
    Particles lightest;
    lightest.resize(1);
    lightest.radius = {r_min};
    check_time_step(protocol.scene, lightest, {pp.density * 4.0 / 3.0 * M_PI * r_min * r_min * r_min}, case_file,
                    "the pour");
    return;
  }
  if (n == 0) throw InputError(fmt::format("{}: the initial state holds no particle", case_file));
  double r_max = 0, r_min = p.radius[0], volume = 0, d_mean = 0;
  for (double r : p.radius) {
    r_max = std::max(r_max, r);
    r_min = std::min(r_min, r);
    volume += 4.0 / 3.0 * M_PI * r * r * r;
    d_mean += 2 * r;
  }
  d_mean /= static_cast<double>(n);
  bool compress = false;
  double p_max = 0;
  for (const StageSpec& s : protocol.stages)
    if (s.kind == StageKind::compress) {
      compress = true;
      p_max = std::max(p_max, s.pressure);
    }
  if (fast_kernel)
    check_list_fits(n, volume, r_max, first.box.perpendicular_widths().minCoeff(), skin, compress, case_file);
  // A relax stage's fix viscous, F -= gamma v, on a free sphere: in this step order (post_force on
  // the half-step velocity) the half-step velocity is multiplied by 1 - gamma dt / m each step, so
  // the explicit step is stable only for dt < 2 m / gamma, m the lightest mass.
  const double m_min = *std::min_element(mass.begin(), mass.end());
  for (const StageSpec& s : protocol.stages)
    if (s.kind == StageKind::relax && s.gamma > 0 && protocol.scene.dt >= 2 * m_min / s.gamma)
      throw InputError(fmt::format(
          "{}: [{}] gamma = {} with [run] dt = {} is unstable for the lightest sphere (mass {:.6g}): the viscous step "
          "needs dt < 2 m / gamma = {:.6g}; expected a smaller gamma or dt (or less polydispersity / a larger "
          "density)",
          case_file, s.label, s.gamma, protocol.scene.dt, m_min, 2 * m_min / s.gamma));
  if (compress && max_overlap > 0) {
    const InteractionParams& law = protocol.scene.interaction;
    const double force = M_PI * d_mean * d_mean * p_max / (6 * 0.74);
    const double overlap = force / law.kn / r_min;
    if (overlap > max_overlap)
      throw InputError(fmt::format(
          "{}: a packing at pressure = {} carries contact overlaps of at least {:.3g} of the smallest radius "
          "(mean force pi d^2 P / (Z phi) over k_n = {}), above the blow-up limit --max-overlap {}; expected a "
          "pressure below {:.3g} (or a larger --max-overlap)",
          case_file, p_max, overlap, law.kn, max_overlap,
          max_overlap * r_min * law.kn * 6 * 0.74 / (M_PI * d_mean * d_mean)));
  }
}

void check_forces_finite(const Snapshot& s, const ContactForces& f, const std::string& input) {
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  double poison = 0;  // x - x is 0 for every finite x, NaN otherwise
  for (std::size_t k = 0; k < f.force.size(); ++k) poison += f.force[k] - f.force[k];
  for (std::size_t k = 0; k < f.torque.size(); ++k) poison += f.torque[k] - f.torque[k];
  if (poison == 0 && f.virial.allFinite()) return;
  // The usual cause: two centres at the same point. Found by sorting the wrapped positions (this
  // path only runs when something is already wrong), each candidate pair confirmed by its minimum
  // image.
  std::vector<Eigen::Vector3d> wrapped(n);
  for (std::size_t i = 0; i < n; ++i)
    wrapped[i] = s.box.wrap(Eigen::Vector3d(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]));
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  const auto key = [&](std::size_t i) { return std::tuple(wrapped[i](0), wrapped[i](1), wrapped[i](2)); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const std::size_t i = order[k], j = order[k + 1];
    if (key(i) != key(j)) continue;
    const Eigen::Vector3d d(p.position[3 * i] - p.position[3 * j], p.position[3 * i + 1] - p.position[3 * j + 1],
                            p.position[3 * i + 2] - p.position[3 * j + 2]);
    if (s.box.minimum_image(d, s.periodic[2]).squaredNorm() != 0) continue;
    throw InputError(fmt::format(
        "{}: particles id {} and id {} have the same centre ({}, {}, {}, periodic images "
        "included); their contact normal is undefined. Expected distinct centres",
        input, std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]), p.position[3 * i],
        p.position[3 * i + 1], p.position[3 * i + 2]));
  }
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(f.force[3 * i + c]) || (!f.torque.empty() && !std::isfinite(f.torque[3 * i + c])))
        throw NumericalError(fmt::format(
            "{}: the contact force or torque on particle id {} is not finite; nothing written "
            "(check the case's parameters and the radii near it)",
            input, p.id[i]));
  throw NumericalError(fmt::format("{}: the pair virial is not finite; nothing written", input));
}

}  // namespace jampack::sim
