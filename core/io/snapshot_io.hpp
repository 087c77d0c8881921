// Reading and writing snapshots in every format jampack speaks.
//
//   LAMMPS text dump  (.dump, .lammpstrj, optionally .gz)   read: any frame; write: one frame
//   LAMMPS data file  (.data, atom_style sphere)            read/write
//   H5MD 1.1          (.h5, .h5md, HDF5)                    read: any frame; write: one frame
//   extended XYZ      (.xyz, .extxyz; OVITO's Lattice/Origin)  read/write
//
// Doubles are written as the shortest text that reads back the same double (at most 17
// significant digits) or as IEEE doubles (HDF5), so a round trip through any format reproduces ids,
// radii, velocities and the box bit for bit. (LAMMPS files state a box by its bounds: a box that
// did not come from such a file can read back one ulp off; see core/io/lammps_box.hpp.)
// Every malformed input raises InputError naming the file, the line (or dataset) and what was
// expected; nothing is ever read partially without an error.
#pragma once
#include <string>

#include "core/particles.hpp"
#include "core/provenance.hpp"

namespace jampack::io {

enum class Format { lammps_dump, lammps_data, h5md, xyz };

// "dump", "data", "h5md", "xyz" (also "lammpstrj", "h5", "extxyz").
Format parse_format(const std::string& name);
std::string format_name(Format f);
// From the file extension (a trailing .gz is looked through). Throws InputError if unknown.
Format format_from_path(const std::string& path);

struct ReadOptions {
  // Frame index, 0-based; negative counts from the end (-1 = last frame, the default).
  long frame = -1;
  // Only ids, types, positions and the box are needed (S(q), window counts): readers that can
  // skip the other arrays do (H5MD), which saves their memory and reading time.
  bool positions_only = false;
  // H5MD is parsed in a child process (io::read_h5md); true parses it here, for the fuzz harness,
  // whose coverage and sanitizers must see HDF5's code.
  bool h5md_in_process = false;
};

// What every reader and writer checks: array sizes, finite values, positive radii, unique ids,
// positions within 2^20 cell lengths of the box. InputError naming `where`.
void validate_snapshot(const Snapshot& snapshot, const std::string& where);

Snapshot read_snapshot(const std::string& path, Format format, const ReadOptions& options = {});
inline Snapshot read_snapshot(const std::string& path, const ReadOptions& options = {}) {
  return read_snapshot(path, format_from_path(path), options);
}

// Writes to `path + ".tmp"` first and renames on success, so an existing file is never left
// half-written. Provenance goes where the format has room for it (H5MD: /jampack group; text:
// comment lines or header).
void write_snapshot(const std::string& path, Format format, const Snapshot& snapshot,
                    const Provenance& provenance);
inline void write_snapshot(const std::string& path, const Snapshot& snapshot,
                           const Provenance& provenance) {
  write_snapshot(path, format_from_path(path), snapshot, provenance);
}

}  // namespace jampack::io
