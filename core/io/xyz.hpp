// Extended XYZ as written by ASE and OVITO (libAtoms extxyz convention), plain or gzip.
// Each frame is
//   N
//   Lattice="ax ay az bx by bz cx cy cz" Origin="ox oy oz" Properties=species:S:1:pos:R:3:...
//       Time=T Timestep=S pbc="T T T"                     (all on the second line)
//   N lines, one per particle, with the columns named in Properties.
// Lattice lists the edge vectors a, b, c (the columns of the cell matrix H); Origin (OVITO) is the
// cell's lower corner, 0 if absent (ASE has none). Keys may come in any order and are compared
// without case; values are "quoted" (with \" and \\ escapes) or bare; keys jampack does not use
// (energy=..., the jampack_* provenance keys) are ignored; pbc is "T T F" (or True/False/1/0).
//
// Reading, Properties (name:type:count):
//   type:I:1       the LAMMPS atom type, when present;
//   species:S:1    otherwise the types: chemical symbols (ASE) or type names (OVITO) become types
//                  1, 2, 3... in the order of their first appearance (exact spelling), integers
//                  (as jampack wrote before it wrote type) are the types themselves; a file mixes
//                  neither. Also species:I:1, and type:S:1 read as species.
//   pos:R:3, radius:R:1, id:I:1, velo:R:3, omega:R:3 (angular velocity), and the two jampack writes
//   for lossless conversion, image:I:3 (image flags) and density:R:1;
//   momenta:R:3 and masses:R:1 as ASE writes them: velocity = momenta / mass, and with radius the
//   density mass / (4/3 pi r^3) (without radius the masses serve the momenta only). ASE writes no
//   masses when they are its defaults, so momenta without masses read only if every species is X
//   (ASE's mass of X is 1); otherwise an InputError asks for masses.
// Any other property is an InputError naming it.
// The cell: a Lattice in LAMMPS's restricted triclinic form (a along x, b in the x-y plane with
// b_y > 0, c_z > 0) is taken as it is, bit for bit. Any other right-handed Lattice (ASE writes
// cells in any orientation) is rotated into that form, as LAMMPS does a general triclinic box
// (Howto_triclinic): R's rows are e1 = a/|a|, e2 = the unit part of b normal to a, e3 = e1 x e2,
// so the box becomes lx = |a|, xy = b.e1, ly = b.e2, xz = c.e1, yz = c.e2, lz = c.e3, and every
// position turns about the cell origin o, r' = o + R (r - o) (velocities and angular velocities
// v' = R v; image flags count edge vectors and stay). Edges and positions then agree with an
// exact rotation to a few ulps of the box size. The rotation is reported through XyzReadInfo. A
// left-handed or flat Lattice is an InputError naming the file, the line and the Lattice.
// Several frames follow each other; ReadOptions::frame selects one.
//
// Writing: one frame, Properties=species:S:1:pos:R:3[:radius:R:1]:id:I:1:type:I:1[:velo:R:3]
// [:omega:R:3][:image:I:3][:density:R:1], species X (ASE's dummy element: ASE refuses any species
// that is not a chemical symbol) and the LAMMPS type in the type column, the shortest text that
// reads back each double bit for bit, and provenance as jampack_version, jampack_command,
// jampack_input, jampack_input_checksum. ASE reads such a file (the cell, pbc and positions bit
// for bit; type, id, radius, velo... as arrays of those names; Origin, Time, Timestep into
// atoms.info). OVITO maps both species and type to its particle type and keeps the first column,
// species, so it shows one type X; the LAMMPS type is the type column.
#pragma once
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/io/snapshot_io.hpp"
#include "core/io/text_writer.hpp"
#include "core/particles.hpp"
#include "core/provenance.hpp"

namespace jampack::io {

// What read_xyz did beyond filling the Snapshot (which has no field for either).
struct XyzReadInfo {
  // type_symbols[t - 1]: the species of type t (the symbol or name it was read from; empty for a
  // type that came from integers only). Empty when the file had no species column.
  std::vector<std::string> type_symbols;
  // true when the Lattice was not in LAMMPS form and was rotated: r' = origin + rotation (r - origin)
  bool rotated = false;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d lattice = Eigen::Matrix3d::Identity();  // the file's Lattice, columns a, b, c
  // "key = value" lines for Provenance::extra: the rotation and the symbol of each type, if any.
  std::vector<std::string> notes() const;
};

Snapshot read_xyz(const std::string& path, const ReadOptions& options = {},
                  XyzReadInfo* info = nullptr);

void write_xyz(TextFileWriter& out, const Snapshot& snapshot, const Provenance& provenance);

// Extra per-particle columns after the standard ones (e.g. jampack coord's n_W8:I:1, c_W8:R:1,
// which OVITO and ASE read as particle properties): one value per particle, integers written as
// such when `integer`.
using XyzColumn = ParticleProperty;
void write_xyz(TextFileWriter& out, const Snapshot& snapshot, const Provenance& provenance,
               const std::vector<XyzColumn>& extra);

}  // namespace jampack::io
