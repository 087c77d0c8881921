#include "app/dem_state.hpp"
#include "sim/pour.hpp"

#include "app/cli_checks.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/run_directory.hpp"
#include "core/io/snapshot_io.hpp"
#include "sim/kinetic.hpp"
#include "sim/random_start.hpp"
#include "sim/run_checks.hpp"

namespace jampack::app {

DemState load_dem_state(const std::string& input, long frame, const std::string& case_file) {
  DemState d;
  d.scene = read_scene(case_file);
  io::ReadOptions ro;
  ro.frame = frame;
  d.snapshot = io::read_snapshot(input, ro);
  Particles& p = d.snapshot.particles;
  const std::size_t n = p.size();
  const std::string scene_now = describe_scene(d.scene);
  const bool has_state = !d.snapshot.contact_history.empty() || !d.snapshot.wall_history.empty() ||
                         p.force.size() == 3 * n;
  if (has_state && !d.snapshot.scene_parameters.empty() && d.snapshot.scene_parameters != scene_now) {
    // The first line that differs, as "was ..., now ...".
    const std::vector<io::DifferingLine> lines = io::differing_lines(d.snapshot.scene_parameters, scene_now);
    const std::string differs =
        lines.empty() ? std::string("the parameter lists differ")
                      : fmt::format("it was run with '{}', {} has '{}'", lines[0].then.value_or("(none)"), case_file,
                                    lines[0].now.value_or("(none)"));
    throw InputError(fmt::format(
        "{}: its springs and forces were computed under another scene ({}); continue it with the "
        "case file it was run with, or start afresh from its positions (jampack convert it to .data)",
        input, differs));
  }
  d.snapshot.scene_parameters = scene_now;
  if (!p.has_radius()) p.radius.assign(n, 0.5 * d.scene.particles.diameter);
  if (!p.has_velocity()) p.velocity.assign(3 * n, 0.0);
  if (!p.has_omega()) p.omega.assign(3 * n, 0.0);
  if (p.force.size() != 3 * n) p.force.assign(3 * n, 0.0);
  if (p.torque.size() != 3 * n) p.torque.assign(3 * n, 0.0);
  d.mass = sphere_masses(p, d.scene.particles.density);
  sim::check_time_step(d.scene, p, d.mass, case_file, input);
  if (d.scene.walls.any()) {
    d.snapshot.periodic = {true, true, false};
    const WallParams& w = d.scene.walls;
    for (std::size_t i = 0; i < n; ++i) {
      const double z = p.position[3 * i + 2];
      if ((w.lower && !(z > w.z_lower)) || (w.upper && !(z < w.z_upper)))
        throw InputError(fmt::format(
            "{}: particle id {} at z = {} is not between the walls of {} ({}); expected every "
            "centre strictly inside",
            input, p.id[i], z, case_file,
            w.lower && w.upper ? fmt::format("zlo = {}, zhi = {}", w.z_lower, w.z_upper)
            : w.lower          ? fmt::format("zlo = {}", w.z_lower)
                               : fmt::format("zhi = {}", w.z_upper)));
      // A sphere pressed more than half its radius into a wall (a packing made periodic in z
      // and put between walls at its box faces): its first wall force would blow the state up.
      const double r = p.radius[i];
      const double into = std::max(w.lower ? r - (z - w.z_lower) : 0.0, w.upper ? r - (w.z_upper - z) : 0.0);
      if (into > 0.5 * r)
        throw InputError(fmt::format(
            "{}: particle id {} at z = {} overlaps a wall of {} by {:.3g} of its radius: the state was not made "
            "between these walls (a packing periodic in z?); expected overlaps below half a radius, e.g. walls "
            "at least a radius outside the centres",
            input, p.id[i], z, case_file, into / r));
    }
  }
  return d;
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

sim::RunState make_initial_state(const Protocol& protocol, const std::string& case_file,
                                 std::string& description, std::string& input) {
  sim::RunState state;
  const Scene& scene = protocol.scene;
  input.clear();
  if (protocol.initial.kind == InitialSpec::Kind::random) {
    state.snapshot = sim::random_start(protocol.initial.n, protocol.initial.phi0, scene.particles,
                                       protocol.seed);
    state.mass = sphere_masses(state.snapshot.particles, scene.particles.density);
    sim::check_time_step(scene, state.snapshot.particles, state.mass, case_file, "the random start");
    description = fmt::format("random: n = {}, phi0 = {}, seed = {}, polydispersity = {}",
                              protocol.initial.n, protocol.initial.phi0, protocol.seed,
                              scene.particles.polydispersity);
  } else if (protocol.initial.kind == InitialSpec::Kind::empty) {
    state.snapshot = sim::empty_pour_box(protocol);
    description = fmt::format("empty: box_xy = [{}, {}] above the floor at z = {}", protocol.initial.box_xy[0],
                              protocol.initial.box_xy[1], scene.walls.z_lower);
  } else {
    DemState d = load_dem_state(protocol.initial.file, protocol.initial.frame, case_file);
    state.snapshot = std::move(d.snapshot);
    state.mass = std::move(d.mass);
    input = protocol.initial.file;
    description = fmt::format("file: {} (frame {})", protocol.initial.file, protocol.initial.frame);
  }
  state.snapshot.triclinic_box = has_triclinic_stage(protocol);
  state.snapshot.scene_parameters = describe_scene(scene);
  return state;
}

Eigen::Matrix3d pressure_tensor(const Snapshot& s, const std::vector<double>& mass,
                                const Eigen::Matrix3d& virial) {
  return sim::stress_tensor(s.box, sim::kinetic_sums(s.particles, mass, true).tensor, virial);
}

void add_kernel_options(CLI::App* c, KernelOptions& o, const std::string& max_overlap_help) {
  c->add_option("--kernel", o.kernel, "fast (cell + Verlet list) or reference (all pairs)")
      ->default_val("fast")
      ->check(CLI::IsMember({"fast", "reference"}));
  c->add_option("--threads", o.threads, "OpenMP threads (default: all)")->check(integer_in(1, max_threads));
  c->add_option("--skin", o.skin, "neighbour-list skin (length; default 0.1 diameter)")->check(positive_number);
  c->add_option("--max-overlap", o.max_overlap, max_overlap_help)->default_val(0.5)->check(positive_number);
  c->add_flag("--no-check", o.no_check, "skip the fast-vs-reference check on a sample");
  add_check_tolerance_options(c, o.check_tolerances);
}

void add_check_tolerance_options(CLI::App* c, compare::ContactTolerances& t) {
  c->add_option("--check-force-tolerance", t.force,
                "the check's largest force, torque and virial difference, relative to the largest value")
      ->capture_default_str()
      ->check(non_negative_number);
  c->add_option("--check-trajectory-tolerance", t.trajectory,
                "the check's largest position (diameters), velocity, spin, spring (and moving-box)\n"
                "difference after its steps, relative")
      ->capture_default_str()
      ->check(non_negative_number);
}

}  // namespace jampack::app
