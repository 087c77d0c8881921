#include "core/io/snapshot_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/h5md.hpp"
#include "core/io/lammps_data.hpp"
#include "core/io/lammps_dump.hpp"
#include "core/io/output_files.hpp"
#include "core/io/text_reader.hpp"
#include "core/io/text_writer.hpp"
#include "core/io/xyz.hpp"

namespace jampack::io {
namespace {

bool is_gzip_path(const std::string& path) { return to_lower(path).ends_with(".gz"); }

// Fractional coordinates farther than this from the cell are refused: beyond 2^20 cell lengths
// wrapping a coordinate into the cell loses more than 20 of the 53 bits of its position, and a
// value like 1e308 is a corrupt file, not a position.
constexpr double max_cells_from_box = 1 << 20;

// What Particles::validate cannot see without the box, and what LAMMPS refuses too: ids must be
// unique, positions near the cell.
void validate_against_box(const Snapshot& s, const std::string& where) {
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  if (n == 0) return;
  // Unique ids: a bitmap when the ids lie in a range of about n (the usual 1..n), a sort otherwise.
  const auto [lo, hi] = std::minmax_element(p.id.begin(), p.id.end());
  const auto report = [&](std::int64_t id) {
    throw InputError(fmt::format("{}: particle id {} appears more than once; expected unique ids "
                                 "(LAMMPS refuses duplicate atom IDs too)",
                                 where, id));
  };
  if (static_cast<double>(*hi) - static_cast<double>(*lo) < 4.0 * static_cast<double>(n)) {
    std::vector<bool> seen(static_cast<std::size_t>(*hi - *lo) + 1, false);
    for (const std::int64_t id : p.id) {
      const auto k = static_cast<std::size_t>(id - *lo);
      if (seen[k]) report(id);
      seen[k] = true;
    }
  } else {
    std::vector<std::int64_t> sorted = p.id;
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end()) report(*twice);
  }
  const Eigen::Matrix3d& Hi = s.box.inverse();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d r(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
    const Eigen::Vector3d f = Hi * (r - s.box.origin());
    if (!(f.cwiseAbs().maxCoeff() <= max_cells_from_box))
      throw InputError(fmt::format(
          "{}: particle id {} at ({}, {}, {}) lies {:.3g} cell lengths from the box; expected "
          "positions within 2^20 cell lengths of it",
          where, p.id[i], r(0), r(1), r(2), f.cwiseAbs().maxCoeff()));
  }
}

}  // namespace

void validate_snapshot(const Snapshot& s, const std::string& where) {
  s.particles.validate(where);
  validate_against_box(s, where);
}

Format parse_format(const std::string& name) {
  const std::string n = to_lower(name);
  if (n == "dump" || n == "lammpstrj" || n == "lammps_dump") return Format::lammps_dump;
  if (n == "data" || n == "lammps_data") return Format::lammps_data;
  if (n == "h5md" || n == "h5") return Format::h5md;
  if (n == "xyz" || n == "extxyz") return Format::xyz;
  throw InputError(fmt::format("unknown file format '{}'; expected dump, data, h5md or xyz", name));
}

std::string format_name(Format f) {
  switch (f) {
    case Format::lammps_dump:
      return "dump";
    case Format::lammps_data:
      return "data";
    case Format::h5md:
      return "h5md";
    case Format::xyz:
      return "xyz";
  }
  return "unknown";
}

Format format_from_path(const std::string& path) {
  std::string name = to_lower(path);
  if (name.ends_with(".gz")) name.resize(name.size() - 3);
  const std::size_t slash = name.find_last_of('/');
  const std::size_t dot = name.find_last_of('.');
  const std::string extension =
      dot == std::string::npos || (slash != std::string::npos && dot < slash)
          ? ""
          : name.substr(dot + 1);
  if (extension == "dump" || extension == "lammpstrj") return Format::lammps_dump;
  if (extension == "data") return Format::lammps_data;
  if (extension == "h5" || extension == "h5md") return Format::h5md;
  if (extension == "xyz" || extension == "extxyz") return Format::xyz;
  throw InputError(fmt::format(
      "{}: cannot tell the format from the name; expected .dump or .lammpstrj (LAMMPS dump), .data "
      "(LAMMPS data), .h5 or .h5md (H5MD), .xyz or .extxyz (extended XYZ), text ones optionally "
      "with .gz; or state the format (--from / --to)",
      path));
}

Snapshot read_snapshot(const std::string& path, Format format, const ReadOptions& options) {
  Snapshot s;
  switch (format) {
    case Format::lammps_dump:
      s = read_lammps_dump(path, options);
      break;
    case Format::lammps_data:
      if (options.frame != -1 && options.frame != 0)
        throw InputError(fmt::format("{}: a LAMMPS data file holds one frame; frame {} requested",
                                     path, options.frame));
      s = read_lammps_data(path);
      s.frames_in_file = 1;
      break;
    case Format::h5md:
      s = options.h5md_in_process ? read_h5md_in_process(path, options) : read_h5md(path, options);
      break;
    case Format::xyz: {
      XyzReadInfo info;
      s = read_xyz(path, options, &info);
      s.reader_notes = info.notes();
      break;
    }
  }
  validate_snapshot(s, path);
  return s;
}

void write_snapshot(const std::string& path, Format format, const Snapshot& snapshot,
                    const Provenance& provenance) {
  // Everything that can be checked is checked before the file system is touched.
  snapshot.particles.validate(fmt::format("{} (snapshot to write)", path));
  validate_against_box(snapshot, fmt::format("{} (snapshot to write)", path));
  const bool gzip = is_gzip_path(path);
  if (gzip && format == Format::h5md)
    throw InputError(fmt::format("{}: H5MD files are not gzip-compressed; drop the .gz", path));
  // LAMMPS (2022) refuses a tilt beyond half the edge it leans on: such a box is written as the
  // same lattice with reduced tilts (Box::reduced), the image flags changed to keep every
  // unwrapped position, and the change recorded in the provenance.
  const bool lammps = format == Format::lammps_dump || format == Format::lammps_data;
  Snapshot reduced;
  Provenance reduced_provenance;
  const Snapshot* out_snapshot = &snapshot;
  const Provenance* out_provenance = &provenance;
  if (lammps && !snapshot.box.tilt_problem().empty()) {
    Eigen::Matrix3i M;
    reduced = snapshot;
    reduced.box = snapshot.box.reduced(&M);
    Particles& p = reduced.particles;
    if (p.has_image())
      for (std::size_t i = 0; i < p.size(); ++i) {
        const Eigen::Vector3i n = M * Eigen::Vector3i(p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]);
        for (int c = 0; c < 3; ++c) p.image[3 * i + c] = n(c);
      }
    reduced_provenance = provenance;
    reduced_provenance.extra.push_back(fmt::format(
        "box reduced to LAMMPS's tilt limits (|xy|, |xz| <= lx/2, |yz| <= ly/2): tilts {} {} {} "
        "-> {} {} {}, the same lattice (H = H_reduced M, M = [[1 {} {}] [0 1 {}] [0 0 1]]); "
        "image flags n -> M n",
        snapshot.box.xy(), snapshot.box.xz(), snapshot.box.yz(), reduced.box.xy(),
        reduced.box.xz(), reduced.box.yz(), M(0, 1), M(0, 2), M(1, 2)));
    out_snapshot = &reduced;
    out_provenance = &reduced_provenance;
  }
  TemporaryOutput temporary(path);
  if (format == Format::h5md) {
    write_h5md(temporary.temporary(), path, snapshot, provenance);
  } else {
    TextFileWriter out(temporary.temporary(), path, gzip);
    switch (format) {
      case Format::lammps_dump:
        write_lammps_dump(out, *out_snapshot);
        break;
      case Format::lammps_data:
        write_lammps_data(out, *out_snapshot, *out_provenance);
        break;
      case Format::xyz:
        write_xyz(out, snapshot, provenance);
        break;
      case Format::h5md:
        break;
    }
    out.close();
  }
  temporary.commit();
}

}  // namespace jampack::io
