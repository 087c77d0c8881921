// Extended XYZ as written by ASE and OVITO (libAtoms extxyz convention), plain or gzip.
// Each frame is
//   N
//   Lattice="ax ay az bx by bz cx cy cz" Origin="ox oy oz" Properties=species:S:1:pos:R:3:...
//       Time=T Timestep=S pbc="T T T"                     (all on the second line)
//   N lines, one per particle, with the columns named in Properties.
// Lattice lists the edge vectors a, b, c (the columns of the cell matrix H); Origin (OVITO) is the
// cell's lower corner, 0 if absent. Keys may come in any order and are compared without case;
// values are "quoted" (with \" and \\ escapes) or bare; keys jampack does not use (energy=..., the
// jampack_* provenance keys) are ignored.
// Properties read (name:type:count): species or type (S or I, 1 column, an integer: the LAMMPS
// atom type), pos:R:3, radius:R:1, id:I:1, velo:R:3, omega:R:3 (angular velocity), and the two
// jampack writes for lossless conversion, image:I:3 (image flags) and density:R:1. Any other
// property is an InputError naming it. The cell must be in LAMMPS's restricted triclinic form
// (a along x, b in the x-y plane, as OVITO writes LAMMPS cells); other cells are an InputError.
// Several frames follow each other; ReadOptions::frame selects one.
//
// Writing: one frame, Properties=species:S:1:pos:R:3[:radius:R:1]:id:I:1[:velo:R:3]
// [:omega:R:3][:image:I:3][:density:R:1], the shortest text that reads back each double bit for
// bit, and provenance as jampack_version, jampack_command, jampack_input, jampack_input_checksum.
#pragma once
#include <string>

#include "core/io/snapshot_io.hpp"
#include "core/io/text_writer.hpp"
#include "core/particles.hpp"
#include "core/provenance.hpp"

namespace jampack::io {

Snapshot read_xyz(const std::string& path, const ReadOptions& options = {});

void write_xyz(TextFileWriter& out, const Snapshot& snapshot, const Provenance& provenance);

}  // namespace jampack::io
