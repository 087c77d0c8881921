// LAMMPS text dumps (dump atom / dump custom; LAMMPS doc, dump command), plain or gzip.
//
// A frame is
//   [ITEM: UNITS / ITEM: TIME]  ITEM: TIMESTEP  ITEM: NUMBER OF ATOMS
//   ITEM: BOX BOUNDS [xy xz yz] xx yy zz     (boundary flags: pp periodic; f, s, m not)
//   ITEM: ATOMS <column names>               followed by one line per atom.
// Orthogonal boxes give "lo hi" per axis; triclinic ones "lo_bound hi_bound tilt", the bounding box
// of the tilted cell (see core/io/lammps_box.hpp for the conversion).
//
// Columns read, in any order: id, type; positions as x y z (Cartesian), xs ys zs (scaled,
// r = origin + H s), xu yu zu (unwrapped), xsu ysu zsu (scaled unwrapped), taken from the first
// complete set in that order; ix iy iz (image flags, ignored when the positions are unwrapped,
// which already include them); radius or diameter (radius = diameter/2; radius wins if both);
// vx vy vz; omegax omegay omegaz.
// Columns skipped (standard LAMMPS per-atom quantities jampack does not keep): mol proc procp1
// element mass q mux muy muz mu fx fy fz tqx tqy tqz angmomx angmomy angmomz heatflow temperature,
// and computed ones c_*, f_*, v_*, i_*, d_*, i2_*, d2_*. Any other column is an InputError naming
// it. A missing id column numbers atoms 1..N, a missing type sets type 1. Tilts beyond LAMMPS's
// default limit (|xy| > lx/2, legal with `box tilt large`) are accepted; they must be finite.
//
// Writing: one frame with columns `id type [radius] x y z [ix iy iz] [vx vy vz]
// [omegax omegay omegaz]`, boundary flags pp or ff, doubles as the shortest text that reads back
// bit for bit. ITEM: TIME is written (before ITEM: TIMESTEP, as LAMMPS's `dump_modify time yes`
// does) only when the time is not zero, since some readers (MDAnalysis) expect the frame to start
// with ITEM: TIMESTEP. Dumps have no room for comments: provenance and density are not written.
#pragma once
#include <string>

#include "core/io/snapshot_io.hpp"
#include "core/io/text_writer.hpp"
#include "core/particles.hpp"

namespace jampack::io {

// Reads frame options.frame (0-based, negative from the end). Frames are located by reading only
// their headers and skipping the atom lines; only the chosen frame is parsed.
Snapshot read_lammps_dump(const std::string& path, const ReadOptions& options = {});

void write_lammps_dump(TextFileWriter& out, const Snapshot& snapshot);

}  // namespace jampack::io
