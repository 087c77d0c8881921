// jampack convert: one frame from one file format to another.
#include <cstdio>
#include <fmt/format.h>
#include <limits>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"

namespace jampack::app {
namespace {

struct ConvertArgs {
  std::string input, output, from, to;
  long frame = -1;
  bool positions_only = false;
};

void run_convert(const ConvertArgs& a, Provenance provenance) {
  const io::Format from = a.from.empty() ? io::format_from_path(a.input) : io::parse_format(a.from);
  const io::Format to = a.to.empty() ? io::format_from_path(a.output) : io::parse_format(a.to);
  io::check_output_location(a.output, "OUT");
  io::ReadOptions options;
  options.frame = a.frame;
  Snapshot snapshot = io::read_snapshot(a.input, from, options);
  if (a.positions_only) {  // a configuration to ship or to start from: what it is, none of its dynamics
    Snapshot configuration;  // (a field added to Snapshot later stays out unless named here)
    configuration.box = snapshot.box;
    configuration.periodic = snapshot.periodic;
    configuration.step = snapshot.step;
    configuration.time = snapshot.time;
    configuration.frames_in_file = snapshot.frames_in_file;
    configuration.triclinic_box = snapshot.triclinic_box;
    configuration.reader_notes = std::move(snapshot.reader_notes);
    Particles &from_p = snapshot.particles, &p = configuration.particles;
    p.id = std::move(from_p.id);
    p.type = std::move(from_p.type);
    p.position = std::move(from_p.position);
    p.radius = std::move(from_p.radius);
    p.density = std::move(from_p.density);
    p.image = std::move(from_p.image);
    snapshot = std::move(configuration);
  }
  provenance.set_input(a.input, snapshot.reader_notes);
  io::write_snapshot(a.output, to, snapshot, provenance);
  std::printf("jampack convert: %s (%s) -> %s (%s): %zu particles, step %lld\n", a.input.c_str(),
              io::format_name(from).c_str(), a.output.c_str(), io::format_name(to).c_str(),
              snapshot.particles.size(), static_cast<long long>(snapshot.step));
}

}  // namespace

void add_convert_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* convert = app.add_subcommand(
      "convert",
      "Convert one frame between snapshot formats, keeping everything both formats can hold:\n"
      "  dump  LAMMPS text dump (.dump, .lammpstrj). Reads any frame and the columns id type\n"
      "        x/xs/xu/xsu y.. z.. ix iy iz radius|diameter vx vy vz omegax omegay omegaz;\n"
      "        writes id type radius x y z [ix iy iz] [vx vy vz] [omegax omegay omegaz].\n"
      "  data  LAMMPS data file, atom_style sphere (.data): Atoms and Velocities sections.\n"
      "  h5md  H5MD 1.1 / HDF5 (.h5, .h5md): position, velocity, image, id, species, and\n"
      "        jampack's radius, density, omega and box/offset (the box origin).\n"
      "  xyz   extended XYZ as ASE and OVITO write it (.xyz, .extxyz): Lattice, Origin, pbc and\n"
      "        Properties species pos radius id type velo omega image density; writes species X\n"
      "        (ASE's dummy element) and the LAMMPS type in type. Reads the type column, else\n"
      "        species symbols as types 1, 2, ... in order of appearance (integers as types);\n"
      "        ASE's momenta and masses; a right-handed cell in any orientation, rotated into\n"
      "        LAMMPS form with the positions, velocities and angular velocities.\n"
      "Text formats may be gzip-compressed (a further .gz), when read and when written.\n"
      "Doubles are written so that they read back bit for bit. The box is triclinic as in LAMMPS\n"
      "(a along x, b in the x-y plane). A dump states no density, a data file no boundary\n"
      "flags (read as periodic). The output is written to OUT.tmp and renamed, so an existing\n"
      "OUT is never left half-written; provenance (command, input file and its CRC-32) goes into\n"
      "the data file's comments, the XYZ header and H5MD's /jampack group.");
  convert->add_option("IN", args->input, "input file")->required()->check(CLI::ExistingFile);
  convert->add_flag("--positions-only", args->positions_only,
                    "write ids, types, radii, image flags, positions and the box only: no velocities, spins,\n"
                    "forces, springs, neighbour list or run state (a packing to ship or to start a run from;\n"
                    "compress an H5MD one with Debian's h5repack -f SHUF -f GZIP=9)");
  convert->add_option("OUT", args->output, "output file")->required();
  convert->add_option("--from", args->from,
                      "input format: dump, data, h5md, xyz (default: from IN's extension)");
  convert->add_option("--to", args->to,
                      "output format: dump, data, h5md, xyz (default: from OUT's extension)");
  convert
      ->add_option("--frame", args->frame, "frame to read (0-based; negative counts from the end)")
      ->default_str("-1 (last)")
      ->check(integer_in(std::numeric_limits<long>::min(), std::numeric_limits<long>::max()));
  convert->callback([args, provenance] { run_convert(*args, provenance); });
}

}  // namespace jampack::app
