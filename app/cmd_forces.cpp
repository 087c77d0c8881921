// jampack forces: the per-particle contact force and torque of one configuration (audit tool).
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <numbers>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/output.hpp"
#include "core/contact_params.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"
#include "app/kernel_options.hpp"
#include "sim/dem_state.hpp"
#include "sim/kinetic.hpp"
#include "sim/run_checks.hpp"

namespace jampack::app {
namespace {

struct ForcesArgs {
  std::string input, case_file, output, kernel = "reference";
  long frame = -1;
  double skin = 0;
  int threads = 0;
  bool stress = false;
  std::string springs = "zero";
};

void run_forces(const ForcesArgs& a, Provenance prov) {
  io::check_output_location(a.output, "-o");
  sim::DemState d = sim::load_dem_state(a.input, a.frame, a.case_file);
  prov.set_input(a.input, d.snapshot.reader_notes);
  const Snapshot& s = d.snapshot;
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  // Zero springs: the forces of a first contact step (LAMMPS setup); or the state's own springs.
  const sim::Springs springs = a.springs == "state" ? sim::Springs::of_state : sim::Springs::zero;
  if (springs == sim::Springs::of_state && s.contact_history.empty() && s.wall_history.empty() && n > 0)
    throw InputError(fmt::format("--springs state: {} carries no springs (a run's final.h5 or checkpoint.h5 does); "
                                 "use --springs zero", a.input));
  const sim::StateForces sf = sim::forces_of_state(d, a.kernel, a.skin, a.threads, a.stress, a.input, springs);
  const ContactForces& f = sf.forces;
  const Eigen::Matrix3d& P = sf.pressure;
  prov.extra.push_back(fmt::format("case: {} ({})", a.case_file, file_checksum(a.case_file)));
  prov.extra.push_back(fmt::format("kernel: {}; contacts: {}; {}", sf.kernel_description, f.n_contacts,
                                   springs == sim::Springs::zero ? "springs at zero (first step)"
                                                                 : "the springs of the state (not advanced)"));
  if (d.scene.walls.any() || d.scene.has_gravity())
    prov.extra.push_back(fmt::format(
        "forces include the walls ({} wall contacts, total wall force {:.17g} {:.17g} {:.17g}) and "
        "gravity m g ({} {} {}); the virial below is the pairs' only",
        f.n_wall_contacts, f.wall_force(0), f.wall_force(1), f.wall_force(2), d.scene.gravity[0],
        d.scene.gravity[1], d.scene.gravity[2]));
  if (d.scene.walls.any())
    prov.extra.push_back(fmt::format(
        "walls: z wall force per x-y cross-section lx ly = {:.17g} (the normal stress the walls "
        "carry); the pressure tensor below divides by the box volume, which for a bed between "
        "walls is the box's z extent, not the bed's",
        f.wall_force(2) / (s.box.lx() * s.box.ly())));
  prov.extra.push_back(fmt::format(
      "pair virial W (rows a, columns b; W_ab = sum r_a F_b): {:.17g} {:.17g} {:.17g} / {:.17g} "
      "{:.17g} {:.17g} / {:.17g} {:.17g} {:.17g}",
      f.virial(0, 0), f.virial(0, 1), f.virial(0, 2), f.virial(1, 0), f.virial(1, 1),
      f.virial(1, 2), f.virial(2, 0), f.virial(2, 1), f.virial(2, 2)));
  prov.extra.push_back(fmt::format(
      "pressure tensor (K + W)/V, K with rotation (temp/sphere): xx {:.17g} yy {:.17g} zz {:.17g} "
      "xy {:.17g} xz {:.17g} yz {:.17g}; P = {:.17g}",
      P(0, 0), P(1, 1), P(2, 2), P(0, 1), P(0, 2), P(1, 2), P.trace() / 3));
  std::string out = prov.as_comment_lines() + "id,fx,fy,fz,tx,ty,tz";
  if (a.stress) out += ",z,wxx,wxy,wxz,wyx,wyy,wyz,wzx,wzy,wzz";
  out += "\n";
  for (std::size_t i = 0; i < n; ++i) {
    out += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", p.id[i],
                       f.force[3 * i], f.force[3 * i + 1], f.force[3 * i + 2], f.torque[3 * i],
                       f.torque[3 * i + 1], f.torque[3 * i + 2]);
    if (a.stress) {
      out += fmt::format(",{}", f.contacts[i]);
      for (int k = 0; k < 9; ++k) out += fmt::format(",{:.17g}", f.particle_virial[9 * i + k]);
    }
    out += "\n";
  }
  write_text_file_atomically(a.output, out);
  fmt::print("jampack forces: N = {}, contacts = {}, P = {:.6g} -> {}\n", n, f.n_contacts,
             P.trace() / 3, a.output);
}

}  // namespace

void add_forces_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<ForcesArgs>();
  CLI::App* c = app.add_subcommand(
      "forces",
      "Per-particle contact force and torque of one configuration, with the springs at zero (the\n"
      "first step of a contact, as LAMMPS's setup), for the contact law of a case file (and its\n"
      "flat walls and gravity, if it has them).\n"
      "Velocities and angular velocities come from the file (LAMMPS data Velocities section or\n"
      "H5MD). Output CSV: id,fx,fy,fz,tx,ty,tz; the pair virial and the pressure tensor\n"
      "(translational + rotational kinetic part, as LAMMPS temp/sphere) in # lines.");
  c->add_option("input", args->input, "LAMMPS data file, dump, H5MD or extended XYZ")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--case", args->case_file, "scene file (TOML) with [interaction], [run]")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("-o,--output", args->output, "CSV output")->required();
  c->add_option("--kernel", args->kernel,
                "reference (all pairs, O(N^2): the audit default) or fast (cell + Verlet list)")
      ->default_val("reference")
      ->check(CLI::IsMember({"reference", "fast"}));
  c->add_option("--skin", args->skin, "fast kernel: neighbour-list skin (length; default 0.1 diameter)")
      ->check(positive_number);
  c->add_option("--threads", args->threads, "fast kernel: OpenMP threads (default: all)")
      ->check(integer_in(1, max_threads));
  c->add_option("--frame", args->frame, "frame index (0-based; negative from the end)")
      ->check(integer_in(std::numeric_limits<long>::min(), std::numeric_limits<long>::max()));
  c->add_option("--springs", args->springs,
                "zero: tangential/rolling/twisting springs at zero (LAMMPS setup; a data file has none), or\n"
                "state: the springs an H5MD state of a run carries (final.h5, checkpoint.h5), not advanced")
      ->default_val("zero")
      ->check(CLI::IsMember({"zero", "state"}));
  c->add_flag("--stress", args->stress,
              "add the contact number z and the per-particle pair virial W_i = 1/2 sum_j r_ij F_ij^T\n"
              "(columns wxx..wzz, force x length; sum over particles = the virial in the # lines;\n"
              "divide by a particle volume for a local stress)");
  c->callback([args, provenance] { run_forces(*args, provenance); });
}

}  // namespace jampack::app
