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
#include "app/kernel_options.hpp"
#include "sim/dem_state.hpp"
#include "sim/kinetic.hpp"
#include "sim/run_checks.hpp"
#include "compare/contacts_compare.hpp"
#include "core/errors.hpp"
#include "core/memory.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"
#include "sim/run.hpp"
#include "sim/spatial_sort.hpp"

namespace jampack::app {
namespace {

struct NveArgs {
  std::string input, case_file, output;
  long frame = -1, steps = 0;
  KernelOptions k;
};

void run_nve(const NveArgs& a, Provenance prov) {
  const io::Format out_format = io::format_from_path(a.output);
  io::check_output_location(a.output, "-o");
  sim::DemState d = sim::load_dem_state(a.input, a.frame, a.case_file);
  // Springs survive only in H5MD: a scene that has them is refused a text output before the run.
  if (out_format != io::Format::h5md && sim::SceneLaw(d.scene).has_springs())
    throw UsageError(fmt::format(
        "-o {}: the scene of {} has contact springs, which only H5MD (.h5) keeps; use an .h5 "
        "output (jampack convert can make any other format from it)",
        a.output, a.case_file));
  prov.set_input(a.input, d.snapshot.reader_notes);
  const std::size_t n = d.snapshot.particles.size();
  const double dt = d.scene.dt;
  const int threads = threads_or_all(a.k.threads);
  omp_set_num_threads(threads);
  const double skin = sim::list_skin(a.k.skin, d.scene.particles);
  if (a.k.kernel == "fast" && !a.k.no_check) {
    // The gate, on a sample of this scene, before the fast kernel touches the real packing.
    const auto k = compare::check_contact_kernel(sim::SceneLaw(d.scene), d.scene.particles, dt,
                                                 compare::gate_spheres, compare::gate_steps, threads, false,
                                                 a.k.check_tolerances);
    fmt::print(stderr,
               "contact-kernel check (300 spheres of this scene, 1000 steps): same contacts, "
               "|dF| <= {:.2g}, |dx| <= {:.2g} diameters\n",
               k.forces.force_error, k.trajectory.position_error);
  }
  const bool restart = !d.snapshot.contact_history.empty() || !d.snapshot.wall_history.empty();
  sim::RunState state{std::move(d.snapshot), std::move(d.mass), {}};
  sim::Run run(sim::SceneLaw(d.scene), dt, a.k.kernel, skin, threads, state);
  // LAMMPS's setup: forces of the current state, springs not advanced. A state written by jampack
  // nve carries its forces and springs: then the setup is skipped so that a continued run equals
  // an uninterrupted one bit for bit.
  const bool have_forces = restart && state.snapshot.particles.force.size() == 3 * n;
  if (!have_forces) run.setup();
  sim::check_forces_finite(state.snapshot, state.forces, a.input);
  const auto t0 = std::chrono::steady_clock::now();
  for (long step = 1; step <= a.steps; ++step) {
    run.step();
    sim::check_blow_up(state.snapshot, state.forces, a.k.max_overlap, step, dt, "--max-overlap");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.snapshot.time += a.steps * dt;
  run.store_springs();
  // The kernel's list is not needed for writing: free it first (the write is the peak otherwise).
  const std::string engine_description = run.kernel_description();
  run.release_kernel();
  // Written in id order, as `jampack run`'s files; a run continued from the file re-derives the
  // particle order of this one from the list reference (sim::Run), so the order is not needed.
  sim::permute(state.snapshot, state.mass, sim::id_order(state.snapshot.particles));
  Snapshot& out = state.snapshot;
  const ContactForces& f = state.forces;
  if ((!out.contact_history.empty() || !out.wall_history.empty()) && out_format != io::Format::h5md)
    throw std::logic_error(fmt::format("{}: springs of a scene without springs", a.output));
  const Eigen::Matrix3d P = sim::pressure_tensor(out, state.mass, f.virial);
  prov.extra.push_back(fmt::format("case: {} ({})", a.case_file, file_checksum(a.case_file)));
  prov.extra.push_back(fmt::format("nve: {} steps of dt {} from step {}, kernel {}", a.steps, dt,
                                   out.step - a.steps, engine_description));
  io::write_snapshot(a.output, out_format, out, prov);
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
  add_kernel_options(c, args->k, "stop if an overlap exceeds this fraction of the smaller radius");
  c->add_option("--frame", args->frame, "frame index of INPUT (0-based; negative from the end)")
      ->check(integer_in(std::numeric_limits<long>::min(), std::numeric_limits<long>::max()));
  c->callback([args, provenance] { run_nve(*args, provenance); });
}

}  // namespace jampack::app
