// Writes the seed corpora of the fuzz harnesses (tests/fuzz/fuzz_reader.cpp) into OUT/<reader>/:
// small files in every format written by jampack's own writers (with and without the optional
// arrays, tilted boxes, two-frame files), the repository's inputs cut down to a few atoms
// (tests/data/*.data, cases/packings/*.data.gz, cases/*.toml) and hand-written variants of the
// inputs in tests/test_io.cpp (scaled/unwrapped dump columns, data sections in any order).
// Snapshot seeds carry the harness's flag byte (0: plain file, 1: gzip, 2: positions only,
// 4/8/12: frames 0, 1, -2) in front of the file's bytes.
//
// usage: make_seeds SOURCE_DIR OUT_DIR
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/snapshot_io.hpp"
#include "tests/random_snapshots.hpp"

using namespace jampack;
namespace fs = std::filesystem;

namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string read_maybe_gzip(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  std::string text;
  char buffer[65536];
  int n;
  while ((n = gzread(f, buffer, sizeof buffer)) > 0) text.append(buffer, n);
  gzclose(f);
  return text;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Writes `bytes` as a seed with each of the given flag bytes in front.
void seed(const fs::path& dir, const std::string& name, const std::string& bytes,
          std::initializer_list<int> flags) {
  for (int f : flags) write_bytes(dir / fmt::format("{}.f{}", name, f), std::string(1, char(f)) + bytes);
}

// tests/random_snapshots.hpp's snapshot; a full one periodic in z and with springs.
Snapshot snapshot(std::size_t n, unsigned seed_value, bool full, bool tilted) {
  Snapshot s = testing::random_snapshot(n, seed_value, full, tilted);
  s.step = 1000 + seed_value;
  s.periodic = {true, true, !full};
  const Particles& p = s.particles;
  if (full && n >= 2) {
    ContactHistoryRecord c;
    c.id_i = std::min(p.id[0], p.id[1]);  // pairs are stored with id_i < id_j
    c.id_j = std::max(p.id[0], p.id[1]);
    c.xi[0] = 1e-3;
    c.xi_roll[1] = 2e-3;
    c.xi_twist = 0.1;
    s.contact_history.push_back(c);
    c.id_j = 0;
    s.wall_history.push_back(c);
    s.list_reference_position = p.position;
    s.list_skin = 0.3;
  }
  return s;
}

// A file written by jampack's writer for `format`, read back as bytes.
std::string written(const Snapshot& s, io::Format format, const fs::path& scratch) {
  const fs::path path = scratch / ("seed." + io::format_name(format));
  Provenance provenance;
  provenance.command_line = "make_seeds";
  io::write_snapshot(path.string(), format, s, provenance);
  std::string bytes = read_bytes(path.string());
  fs::remove(path);
  return bytes;
}

// A LAMMPS data file (as LAMMPS writes it) cut down to its first `keep` atoms and velocities.
std::string cut_data_file(const std::string& text, std::size_t keep) {
  std::istringstream in(text);
  std::string line, out;
  enum { header, atoms, velocities } section = header;
  std::size_t kept = 0;
  bool blank_after_title = false;
  while (std::getline(in, line)) {
    if (line.find(" atoms") != std::string::npos && section == header) {
      out += fmt::format("{} atoms\n", keep);
      continue;
    }
    if (line.rfind("Atoms", 0) == 0) { section = atoms; kept = 0; blank_after_title = true; out += line + "\n"; continue; }
    if (line.rfind("Velocities", 0) == 0) { section = velocities; kept = 0; blank_after_title = true; out += line + "\n"; continue; }
    if (section == header) { out += line + "\n"; continue; }
    if (line.empty()) {
      if (blank_after_title) { out += "\n"; blank_after_title = false; }
      continue;
    }
    if (kept < keep) { out += line + "\n"; ++kept; if (kept == keep) out += "\n"; }
  }
  return out;
}

std::string dump_text(const std::string& atoms_header, const std::vector<std::string>& lines,
                      const std::string& bounds, const std::string& box_item) {
  std::string text = fmt::format("ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n{}\n{}\n{}ITEM: ATOMS {}\n",
                                 lines.size(), box_item, bounds, atoms_header);
  for (const auto& l : lines) text += l + "\n";
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_seeds SOURCE_DIR OUT_DIR\n";
    return 2;
  }
  const fs::path source = argv[1], out = argv[2];
  for (const char* r : {"dump", "data", "xyz", "h5md", "case"}) fs::create_directories(out / r);
  const fs::path scratch = out / "scratch";
  fs::create_directories(scratch);

  const std::vector<Snapshot> snapshots = {snapshot(0, 1, false, false), snapshot(1, 2, false, false),
                                           snapshot(5, 3, true, true), snapshot(4, 4, false, true)};
  const std::pair<io::Format, const char*> text_formats[] = {
      {io::Format::lammps_dump, "dump"}, {io::Format::lammps_data, "data"}, {io::Format::xyz, "xyz"}};
  for (const auto& [format, name] : text_formats) {
    for (std::size_t k = 0; k < snapshots.size(); ++k)
      seed(out / name, fmt::format("jampack{}", k), written(snapshots[k], format, scratch), {0, 1, 2});
    if (format != io::Format::lammps_data) {  // two frames, then each frame selector
      const std::string two = written(snapshots[2], format, scratch) + written(snapshots[3], format, scratch);
      seed(out / name, "two_frames", two, {0, 1, 4, 8, 12});
    }
  }
  for (std::size_t k = 0; k < snapshots.size(); ++k)
    seed(out / "h5md", fmt::format("jampack{}", k), written(snapshots[k], io::Format::h5md, scratch), {0, 2});

  // The repository's LAMMPS data files, cut to a few atoms (LAMMPS's own formatting kept).
  for (const auto& entry : fs::directory_iterator(source / "tests/data"))
    if (entry.path().extension() == ".data")
      seed(out / "data", entry.path().stem().string() + "_cut",
           cut_data_file(read_bytes(entry.path().string()), 6), {0, 1});
  for (const auto& entry : fs::directory_iterator(source / "cases/packings"))
    seed(out / "data", entry.path().filename().string() + "_cut",
         cut_data_file(read_maybe_gzip(entry.path().string()), 4), {0, 1});
  // tests/test_io.cpp: sections in any order, comments.
  seed(out / "data", "sections_any_order",
       "t\n\n2 atoms\n\n0 10 xlo xhi\n0 10 ylo yhi\n0 10 zlo zhi\n\nVelocities\n\n5 1 1 1 0 0 0\n"
       "3 2 2 2 0 0 0\n\nAtoms # sphere\n\n3 2 1.0 1.5 1 1 1\n5 1 0.5 2.0 2 2 2  # a comment\n",
       {0});

  // Dumps with scaled, unwrapped and shuffled columns (tests/test_io.cpp).
  {
    const testing::DumpColumnVariants d = testing::dump_column_variants(snapshots[2]);
    seed(out / "dump", "scaled", dump_text("xs ys zs id type ix iy iz", d.scaled, d.bounds, d.box_item), {0});
    seed(out / "dump", "unwrapped", dump_text("type zu id mass yu xu c_contacts", d.unwrapped, d.bounds, d.box_item), {0});
    seed(out / "dump", "scaled_unwrapped", dump_text("id xsu ysu zsu", d.scaled_unwrapped, d.bounds, d.box_item), {0});
  }
  seed(out / "xyz", "forces_column",
       "1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:forces:R:3\n1 0 0 0 0 0 0\n", {0});
  seed(out / "xyz", "ovito_origin",
       "2\nLattice=\"10 0 0 1 10 0 0.5 0.5 10\" Origin=\"-5 -5 -5\" pbc=\"T T F\" Time=2.5 "
       "Properties=id:I:1:species:S:1:pos:R:3:radius:R:1:velo:R:3\n"
       "7 1 0 0 0 0.5 0 0 0\n3 2 1 1 1 0.5 0.1 0.2 0.3\n",
       {0, 2});

  // Case files.
  for (const auto& entry : fs::directory_iterator(source / "cases"))
    if (entry.path().extension() == ".toml")
      write_bytes(out / "case" / entry.path().filename(), read_bytes(entry.path().string()));
  fs::remove_all(scratch);
  return 0;
}
