// H5MD 1.1 files (https://www.nongnu.org/h5md/h5md.html), through the HDF5 C API: read in
// core/io/h5md_read.cpp, written in core/io/h5md_write.cpp.
//
// Written (one frame; every element is time-dependent, with value/step/time, and step and time are
// hard links to those of position, as H5MD 1.1 requires of box and image):
//   /h5md                +version = [1, 1]
//     author             +name ($USER, else "unknown")
//     creator            +name = "jampack", +version
//   /particles/all
//     box                +dimension = 3, +boundary = "periodic" or "none" per axis
//       edges            value [frames][3][3] double: the rows are the edge vectors a, b, c
//                        (H5MD 1.1, "Simulation box"), i.e. the transpose of Box::matrix()
//       offset           value [frames][3] double: the box's lower corner (origin), see below
//     position           value [frames][N][3] double, step [frames] int64, time [frames] double
//     velocity           [frames][N][3] double      image   [frames][N][3] int32 (image flags)
//     id                 [frames][N] int64          species [frames][N] int32 (LAMMPS atom type)
//     radius, density    [frames][N] double         omega   [frames][N][3] double (jampack's)
//   /jampack             +program, version, command_line, input_path, input_checksum[, extra]
// Datasets are chunked (one frame, at most 32768 particles per chunk) with an unlimited time axis.
// Object timestamps are not recorded, so the same snapshot gives the same bytes.
//
// The box origin: H5MD 1.1 has no place for it (positions are absolute; the box only states the
// periodic cell). The pre-1.0 H5MD draft had box/offset, "the lower coordinate for all
// directions"; jampack stores the origin there, so a LAMMPS box survives the round trip. Readers
// that do not know it (MDAnalysis, pyh5md) ignore it; jampack reads origin 0 when it is absent.
//
// Reading: the particles group `all`, or the only group in /particles; frame options.frame of
// position; every other element at the same step (time-independent datasets apply to all frames);
// explicit or fixed (scalar step with offset attribute) step storage; cuboid edges (a vector) or
// triclinic edges in LAMMPS's restricted form (a along x, b in the x-y plane). species must be
// stored as integers (an HDF5 enumeration is an InputError). HDF5's own error printing is switched
// off; every failure is an InputError naming the file and the dataset or attribute.
#pragma once
#include <string>

#include "core/io/snapshot_io.hpp"
#include "core/particles.hpp"
#include "core/provenance.hpp"

namespace jampack::io {

// The particle group jampack writes (H5MD: /particles/<group>); a reader also takes a file's only
// group of another name.
inline constexpr const char* h5md_particles_group = "/particles/all";
// The springs (the frame written; contiguous datasets): pairs [P][2] int64 (id_i < id_j),
// tangential [P][3], rolling [P][3] double (spring lengths), twisting [P] double (radians).
inline constexpr const char* h5md_contact_history_group = "/jampack/contact_history";
// The flat-wall springs: particle [P] int64 (ids), tangential [P][3], rolling [P][3], twisting [P].
inline constexpr const char* h5md_wall_history_group = "/jampack/wall_history";

// Parses in a child process (core/io/isolated_read.hpp): HDF5 1.10 crashes or loops on some
// damaged files, which then give an InputError naming the file.
Snapshot read_h5md(const std::string& path, const ReadOptions& options = {});
// The same parse in this process: for the fuzz harness (whose coverage and sanitizers must see
// HDF5's code) and nothing else.
Snapshot read_h5md_in_process(const std::string& path, const ReadOptions& options = {});

// Writes `path`; `name` is the file named in messages (the final path when `path` is temporary).
void write_h5md(const std::string& path, const std::string& name, const Snapshot& snapshot,
                const Provenance& provenance);

}  // namespace jampack::io
