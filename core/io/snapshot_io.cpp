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
#include "core/io/text_reader.hpp"
#include "core/io/text_writer.hpp"
#include "core/io/xyz.hpp"

namespace jampack::io {
namespace {

bool is_gzip_path(const std::string& path) { return to_lower(path).ends_with(".gz"); }

}  // namespace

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
      break;
    case Format::h5md:
      s = read_h5md(path, options);
      break;
    case Format::xyz:
      s = read_xyz(path, options);
      break;
  }
  s.particles.validate(path);
  return s;
}

void write_snapshot(const std::string& path, Format format, const Snapshot& snapshot,
                    const Provenance& provenance) {
  // Everything that can be checked is checked before the file system is touched.
  snapshot.particles.validate(fmt::format("{} (snapshot to write)", path));
  const bool gzip = is_gzip_path(path);
  if (gzip && format == Format::h5md)
    throw InputError(fmt::format("{}: H5MD files are not gzip-compressed; drop the .gz", path));
  const std::string temporary = path + ".tmp";
  try {
    if (format == Format::h5md) {
      write_h5md(temporary, path, snapshot, provenance);
    } else {
      TextFileWriter out(temporary, path, gzip);
      switch (format) {
        case Format::lammps_dump:
          write_lammps_dump(out, snapshot);
          break;
        case Format::lammps_data:
          write_lammps_data(out, snapshot, provenance);
          break;
        case Format::xyz:
          write_xyz(out, snapshot, provenance);
          break;
        case Format::h5md:
          break;
      }
      out.close();
    }
  } catch (...) {
    std::remove(temporary.c_str());
    throw;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(temporary.c_str());
    throw InputError(fmt::format("{}: cannot move the written file {} into place ({})", path,
                                 temporary, std::strerror(error)));
  }
}

}  // namespace jampack::io
