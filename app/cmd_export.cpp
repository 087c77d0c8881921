// jampack export lammps CASE.toml DIR: DIR/in.lammps and DIR/initial.data, a LAMMPS deck that
// runs the protocol of the case file (core/io/lammps_deck.hpp) from the same initial state that
// `jampack run CASE.toml` starts from (the same random centres for the same seed); with
// --create-atoms no data file: LAMMPS places a random start of the same distribution itself.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/output.hpp"
#include "app/kernel_options.hpp"
#include "sim/dem_state.hpp"
#include "sim/kinetic.hpp"
#include "sim/run_checks.hpp"
#include "core/errors.hpp"
#include "core/io/lammps_deck.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"

namespace jampack::app {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string engine, case_file, output_dir;
  double skin = 0;
  bool create_atoms = false;
};

void run_export(const ExportArgs& a, Provenance prov) {
  const Protocol protocol = read_protocol(a.case_file);
  const fs::path dir(a.output_dir);
  io::make_output_directory(a.output_dir, "DIR");
  const std::string deck_path = (dir / "in.lammps").string(), data_path = (dir / "initial.data").string();
  io::check_output_location(deck_path, "DIR");
  if (!a.create_atoms) io::check_output_location(data_path, "DIR");
  io::DeckOptions options;
  options.skin = sim::list_skin(a.skin, protocol.scene.particles);
  options.create_atoms = a.create_atoms;
  const std::string deck = io::lammps_deck(protocol, a.case_file, options, prov.version);
  // LAMMPS's fix press/berendsen refuses a triclinic box (fix_press_berendsen.cpp), which a tri
  // stage or a tilted start makes; jampack run holds such a box's tilts fixed.
  const auto berendsen = std::find_if(protocol.stages.begin(), protocol.stages.end(), [](const StageSpec& s) {
    return s.kind == StageKind::compress && s.barostat == Barostat::berendsen;
  });
  auto refuse_triclinic = [&](const std::string& why, const std::string& remedy) {
    if (berendsen != protocol.stages.end())
      throw InputError(fmt::format("{}: [{}] barostat = \"berendsen\": LAMMPS's fix press/berendsen "
                                   "cannot run on a triclinic box, and {}; {}",
                                   a.case_file, berendsen->label, why, remedy));
  };
  if (has_triclinic_stage(protocol))
    refuse_triclinic("a stage with couple = \"tri\" makes the box triclinic",
                     "use barostat = \"nose_hoover\" there, or no tri stage");
  std::size_t n = static_cast<std::size_t>(protocol.initial.n);
  const bool compress = std::any_of(protocol.stages.begin(), protocol.stages.end(),
                                    [](const StageSpec& s) { return s.kind == StageKind::compress; });
  if (a.create_atoms && protocol.initial.kind == InitialSpec::Kind::random) {
    // LAMMPS places the start: its box and spheres from [initial] n, phi0 and the diameters
    // (uniform in d (1 +- p): <d^3> = d^3 (1 + p^2)).
    const ParticleParams& pp = protocol.scene.particles;
    const double d = pp.diameter, p = pp.polydispersity;
    const double volume = static_cast<double>(n) * M_PI / 6 * d * d * d * (1 + p * p);
    sim::check_list_fits(n, volume, 0.5 * d * (1 + p), std::cbrt(volume / protocol.initial.phi0), options.skin,
                         compress, a.case_file);
  }
  if (has_pour_stage(protocol)) {
    // A pour starts from an empty box: LAMMPS inserts every sphere itself (no initial.data).
    std::string description, input;
    sim::RunState state = sim::make_initial_state(protocol, a.case_file, description, input);
    sim::check_run_feasible(protocol, state.snapshot, state.mass, options.skin, true, 0.0, a.case_file);
    write_text_file_atomically(deck_path, deck);
    std::int64_t total = 0;
    for (const StageSpec& s : protocol.stages) total += s.pour_n;
    fmt::print("jampack export lammps: {} pour stage{}, {} spheres inserted by LAMMPS (fix pour) -> {}\n",
               protocol.stages.size(), protocol.stages.size() == 1 ? "" : "s", total, deck_path);
    return;
  }
  if (!a.create_atoms) {
    std::string description, input;
    sim::RunState state = sim::make_initial_state(protocol, a.case_file, description, input);
    sim::check_run_feasible(protocol, state.snapshot, state.mass, options.skin, true, 0.0, a.case_file);
    if (!state.snapshot.box.is_orthogonal())
      refuse_triclinic(fmt::format("the initial state {} is tilted", description),
                       "use barostat = \"nose_hoover\" there, or an orthogonal start");
    if (!input.empty()) prov.set_input(input);
    prov.extra.push_back("initial state: " + description);
    io::write_snapshot(data_path, io::Format::lammps_data, state.snapshot, prov);
    n = state.snapshot.particles.size();
  }
  write_text_file_atomically(deck_path, deck);
  if (a.create_atoms)
    fmt::print("jampack export lammps: {} stages, N = {} placed by LAMMPS (create_atoms) -> {}\n",
               protocol.stages.size(), n, deck_path);
  else
    fmt::print("jampack export lammps: {} stages, N = {} -> {} and {}\n", protocol.stages.size(), n,
               deck_path, data_path);
}

}  // namespace

void add_export_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* c = app.add_subcommand(
      "export",
      "Writes a LAMMPS deck (DIR/in.lammps) and its initial data file (DIR/initial.data) that run\n"
      "the protocol of a case file with lmp, from the state `jampack run` starts from: the\n"
      "distributed engine for packings beyond one machine.");
  c->add_option("engine", args->engine, "the engine to export for: lammps")
      ->required()
      ->check(CLI::IsMember({"lammps"}));
  c->add_option("case", args->case_file, "case file (TOML) with [initial] and [[stage]] tables")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("dir", args->output_dir, "output directory (created if missing)")->required();
  c->add_option("--skin", args->skin, "neighbor skin of the deck (length; default 0.1 diameter)")
      ->check(positive_number);
  c->add_flag("--create-atoms", args->create_atoms,
              "LAMMPS places the random start itself (create_atoms random: no initial.data; the same\n"
              "distribution, not the same centres as jampack run); for [initial] kind = \"random\" of any N");
  c->callback([args, provenance] { run_export(*args, provenance); });
}

}  // namespace jampack::app
