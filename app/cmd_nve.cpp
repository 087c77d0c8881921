// jampack nve: K velocity-Verlet steps (LAMMPS fix nve/sphere) of a DEM state under the contact
// law of a case file; writes the final state with its contact springs and forces (H5MD), so that
// a run continued from it is bit-for-bit the run that did not stop.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <omp.h>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/exit_codes.hpp"
#include "app/dem_state.hpp"
#include "compare/contacts_compare.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"
#include "sim/spatial_sort.hpp"
#include "sim/verlet.hpp"

namespace jampack::app {
namespace {

struct NveArgs {
  std::string input, case_file, output, kernel = "fast";
  long frame = -1, steps = 0;
  double skin = 0, max_overlap = 0.5;
  int threads = 0;
  bool no_check = false;
};

// A state that has left the model's range: non-finite numbers, or an overlap beyond the given
// fraction of the smaller radius (dt too large for the stiffness, or a scene far from its
// design). Stops the run with what and where.
void check_blow_up(const Snapshot& s, const ContactForces& f, double max_overlap, long step,
                   double dt) {
  const Particles& p = s.particles;
  const long n = static_cast<long>(p.size());
  // x - x is +0 for every finite x and NaN for an infinity or a NaN, so the sum is 0 exactly when
  // every value is finite: one vectorised pass (an && chain of isfinite does not vectorise; it
  // took 5% of a step).
  const double *x = p.position.data(), *v = p.velocity.data(), *w = p.omega.data(),
               *F = p.force.data();
  double poison = 0;
#pragma omp parallel for simd reduction(+ : poison) schedule(static)
  for (long k = 0; k < 3 * n; ++k) poison += ((x[k] - x[k]) + (v[k] - v[k])) + ((w[k] - w[k]) + (F[k] - F[k]));
  if (!(poison == 0))  // find the first culprit for the message
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double x = p.position[3 * i + c], v = p.velocity[3 * i + c], w = p.omega[3 * i + c],
                   F = p.force[3 * i + c];
      if (!std::isfinite(x) || !std::isfinite(v) || !std::isfinite(w) || !std::isfinite(F))
        throw NumericalError(fmt::format(
            "blow-up at step {}: particle id {} has a non-finite position, velocity, spin or "
            "force; reduce dt (now {}) or check the contact parameters",
            step, p.id[i], dt));
    }
  if (f.max_overlap_ratio > max_overlap)
    throw NumericalError(fmt::format(
        "blow-up at step {}: an overlap reached {:.3g} of the smaller radius (limit --max-overlap "
        "{}); reduce dt (now {}) or raise the stiffness, or raise --max-overlap if the scene "
        "starts that overlapped",
        step, f.max_overlap_ratio, max_overlap, dt));
}

void run_nve(const NveArgs& a, Provenance prov) {
  const io::Format out_format = io::format_from_path(a.output);
  io::check_output_location(a.output, "-o");
  DemState d = load_dem_state(a.input, a.frame, a.case_file);
  // Springs survive only in H5MD: a scene that has them is refused a text output before the run.
  if (out_format != io::Format::h5md && sim::SceneLaw(d.scene).has_springs())
    throw UsageError(fmt::format(
        "-o {}: the scene of {} has contact springs, which only H5MD (.h5) keeps; use an .h5 "
        "output (jampack convert can make any other format from it)",
        a.output, a.case_file));
  prov.set_input(a.input);
  Snapshot& s = d.snapshot;
  Particles& p = s.particles;
  const std::size_t n = p.size();
  const double dt = d.scene.dt;
  const int threads = a.threads > 0 ? a.threads : omp_get_max_threads();
  omp_set_num_threads(threads);
  const double skin = a.skin > 0 ? a.skin : 0.1 * d.scene.particles.diameter;
  if (a.kernel == "fast" && !a.no_check) {
    // The gate, on a sample of this scene, before the fast kernel touches the real packing.
    const auto k = compare::check_contact_kernel(sim::SceneLaw(d.scene), d.scene.particles, dt,
                                                 300, 1000, threads);
    fmt::print(stderr,
               "contact-kernel check (300 spheres of this scene, 1000 steps): same contacts, "
               "|dF| <= {:.2g}, |dx| <= {:.2g} diameters\n",
               k.forces.force_error, k.trajectory.position_error);
  }
  auto engine = sim::make_scene_forces(a.kernel, sim::SceneLaw(d.scene), skin, threads);
  const bool restart = !s.contact_history.empty() || !s.wall_history.empty();
  if (restart) {
    engine->set_history(s.contact_history);
    engine->set_wall_history(s.wall_history);
  }
  // The list of the run this state came from, if it was written with the same skin: then the
  // continued run rebuilds exactly that list (and re-sorts at exactly the same steps).
  if (restart && !s.list_reference_position.empty() && s.list_skin == skin)
    engine->set_list_reference(s.list_reference_position);
  double r_max = 0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  ContactForces f;
  auto forces = [&](Particles& q, bool update) {
    // Before every list build from current positions: re-order the particles by cell (cache
    // locality; the springs follow by id). A function of the state only, so deterministic.
    if (engine->will_rebuild_from_current(s.box, q)) sim::permute(q, d.mass, sim::cell_order(s.box, q, 2 * r_max + skin));
    engine->compute(s.box, q, d.mass, dt, update, f);
    std::swap(q.force, f.force);
    std::swap(q.torque, f.torque);
  };
  // LAMMPS's setup: forces of the current state, springs not advanced. A state written by jampack
  // nve carries its forces and springs: then the setup is skipped so that a continued run equals
  // an uninterrupted one bit for bit.
  const bool have_forces = restart && p.force.size() == 3 * n;
  if (!have_forces) forces(p, false);
  check_forces_finite(s, f, a.input);
  // A scene without torques (frictionless pairs and walls) leaves the spins as they are.
  const sim::Rotation rotation = sim::SceneLaw(d.scene).has_torque() ? sim::Rotation::on : sim::Rotation::off;
  const auto t0 = std::chrono::steady_clock::now();
  for (long step = 1; step <= a.steps; ++step) {
    sim::velocity_verlet_step(p, d.mass, dt, [&](Particles& q) { forces(q, true); }, rotation);
    check_blow_up(s, f, a.max_overlap, step, dt);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.step += a.steps;
  s.time += a.steps * dt;
  s.contact_history = engine->history();
  s.wall_history = engine->wall_history();
  s.list_reference_position = engine->list_reference();
  // The kernel's list is not needed for writing: free it first (the write is the peak otherwise).
  const std::string engine_description = engine->description();
  engine.reset();
  s.list_skin = s.list_reference_position.empty() ? 0.0 : skin;
  if ((!s.contact_history.empty() || !s.wall_history.empty()) && out_format != io::Format::h5md)
    throw std::logic_error(fmt::format("{}: springs of a scene without springs", a.output));
  const Eigen::Matrix3d P = pressure_tensor(s, d.mass, f.virial);
  prov.extra.push_back(fmt::format("case: {} ({})", a.case_file, file_checksum(a.case_file)));
  prov.extra.push_back(fmt::format("nve: {} steps of dt {} from step {}, kernel {}", a.steps, dt,
                                   s.step - a.steps, engine_description));
  io::write_snapshot(a.output, out_format, s, prov);
  const double rate = seconds > 0 ? static_cast<double>(n) * a.steps / seconds : 0.0;
  std::string walls;
  if (d.scene.walls.any())
    walls = fmt::format(", wall contacts {}, wall force ({:.6g}, {:.6g}, {:.6g})", f.n_wall_contacts,
                        f.wall_force(0), f.wall_force(1), f.wall_force(2));
  fmt::print("jampack nve: N = {}, {} steps in {:.3f} s = {:.4g} particle-steps/s ({} threads, {}); "
             "contacts {}{}, P = {:.6g} -> {}\n",
             n, a.steps, seconds, rate, threads, engine_description, f.n_contacts, walls,
             P.trace() / 3, a.output);
}

}  // namespace

void add_nve_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<NveArgs>();
  CLI::App* c = app.add_subcommand(
      "nve",
      "K velocity-Verlet steps (LAMMPS fix nve/sphere) of a configuration under the contact law\n"
      "of a case file, in its periodic (triclinic) box, or between the flat z walls and under the\n"
      "gravity the case file gives. Writes the final state; in H5MD with the\n"
      "contact springs and forces, so that `jampack nve` on that file continues the run exactly.\n"
      "Prints particle-steps per second. Before the fast kernel is used, it is checked against\n"
      "the reference on 300 spheres of the same scene (skip with --no-check).");
  c->add_option("input", args->input, "LAMMPS data file, dump, H5MD or extended XYZ")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--case", args->case_file, "scene file (TOML) with [interaction], [particles], [run]; optional [walls], [gravity]")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--steps", args->steps, "number of steps")
      ->required()
      ->check(integer_in(0, 1'000'000'000'000'000));
  c->add_option("-o,--output", args->output, "final state (.h5 keeps the springs)")->required();
  c->add_option("--kernel", args->kernel, "fast (cell + Verlet list) or reference (all pairs)")
      ->default_val("fast")
      ->check(CLI::IsMember({"fast", "reference"}));
  c->add_option("--threads", args->threads, "OpenMP threads (default: all)")
      ->check(integer_in(1, max_threads));
  c->add_option("--skin", args->skin, "neighbour-list skin (length; default 0.1 diameter)")
      ->check(positive_number);
  c->add_option("--max-overlap", args->max_overlap,
                "stop if an overlap exceeds this fraction of the smaller radius")
      ->default_val(0.5)
      ->check(positive_number);
  c->add_option("--frame", args->frame, "frame index of INPUT (0-based; negative from the end)")
      ->check(integer_in(std::numeric_limits<long>::min(), std::numeric_limits<long>::max()));
  c->add_flag("--no-check", args->no_check, "skip the fast-vs-reference check on a sample");
  c->callback([args, provenance] { run_nve(*args, provenance); });
}

}  // namespace jampack::app
