// LAMMPS data files for atom_style sphere (LAMMPS doc, read_data command), plain or gzip.
//
//   title line (LAMMPS's write_data puts "timestep = N" here; jampack reads it, and "time = T")
//   header:  N atoms / n atom types / xlo xhi / ylo yhi / zlo zhi / [xy xz yz]
//   Atoms # sphere       id type diameter density x y z [ix iy iz]
//   Velocities           id vx vy vz wx wy wz          (optional; w = angular velocity)
// Text after '#' is a comment. Sections come in any order; atoms keep the file's order and ids need
// not be sorted; Velocities lines are matched to atoms by id. Other sections (Masses, Pair Coeffs,
// ...) and topology counts in the header (bonds, angles, ...) are skipped. radius = diameter/2.
// A data file states no boundary flags: the snapshot read is periodic in x, y and z.
// Tilts beyond LAMMPS's default limit (legal with `box tilt large`) are accepted if finite.
//
// Writing produces a file that `read_data` accepts (atom_style sphere): provenance as '#' comment
// lines after the title, the xy xz yz line only for a tilted box, image flags if present, and a
// Velocities section if velocities or angular velocities are present (the other written as zero).
// A snapshot without radii is written with diameter 1 (LAMMPS reduced units, sigma = 1); one
// without densities with the density of unit mass, 3 / (4 pi r^3), as in LAMMPS decks that set
// mass 1 per sphere.
#pragma once
#include <string>

#include "core/io/text_writer.hpp"
#include "core/particles.hpp"
#include "core/provenance.hpp"

namespace jampack::io {

Snapshot read_lammps_data(const std::string& path);

void write_lammps_data(TextFileWriter& out, const Snapshot& snapshot, const Provenance& provenance);

}  // namespace jampack::io
