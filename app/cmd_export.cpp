// jampack export lammps CASE.toml DIR: DIR/in.lammps and DIR/initial.data (sim/lammps_export.hpp:
// the deck of the case's protocol from the state `jampack run CASE.toml` starts from); with
// --create-atoms no data file: LAMMPS places a random start of the same distribution itself.
#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/output.hpp"
#include "sim/lammps_export.hpp"
#include "sim/scene_forces.hpp"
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
  const sim::LammpsExport e = sim::export_lammps(protocol, a.case_file, options, prov.version);
  if (e.pour) {
    write_text_file_atomically(deck_path, e.deck);
    fmt::print("jampack export lammps: {} pour stage{}, {} spheres inserted by LAMMPS (fix pour) -> {}\n",
               protocol.stages.size(), protocol.stages.size() == 1 ? "" : "s", e.poured, deck_path);
    return;
  }
  if (e.initial) {
    if (!e.initial_input.empty()) prov.set_input(e.initial_input);
    prov.extra.push_back("initial state: " + e.initial_description);
    io::write_snapshot(data_path, io::Format::lammps_data, *e.initial, prov);
  }
  write_text_file_atomically(deck_path, e.deck);
  if (a.create_atoms)
    fmt::print("jampack export lammps: {} stages, N = {} placed by LAMMPS (create_atoms) -> {}\n",
               protocol.stages.size(), e.n, deck_path);
  else
    fmt::print("jampack export lammps: {} stages, N = {} -> {} and {}\n", protocol.stages.size(), e.n,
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
