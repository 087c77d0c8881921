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
#include "sim/nve.hpp"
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
  sim::RunState state{std::move(d.snapshot), std::move(d.mass), {}};
  sim::NveOptions o;
  o.steps = a.steps;
  o.kernel = a.k.kernel;
  o.threads = threads;
  o.skin = a.k.skin;
  o.max_overlap = a.k.max_overlap;
  o.input = a.input;
  const sim::NveResult r = sim::run_nve(state, d.scene, o);
  const double seconds = r.seconds;
  const std::string& engine_description = r.kernel;
  Snapshot& out = state.snapshot;
  const ContactForces& f = state.forces;
  if ((!out.contact_history.empty() || !out.wall_history.empty()) && out_format != io::Format::h5md)
    throw std::logic_error(fmt::format("{}: springs of a scene without springs", a.output));
  const Eigen::Matrix3d& P = r.pressure;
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
