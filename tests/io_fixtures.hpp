// What the file-format suites share (test_io.cpp: round trips and interoperation;
// test_io_malformed.cpp: malformed input): random snapshots in every format, comparisons of what
// two formats both store, and the error-message helpers.
#pragma once
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>

#include "core/errors.hpp"
#include "core/io/lammps_box.hpp"
#include "core/io/snapshot_io.hpp"
#include "tests/fixtures.hpp"
#include "tests/random_snapshots.hpp"

namespace fs = std::filesystem;

namespace jampack::io_test {

using jampack::testing::contains;
using jampack::testing::read_bytes;
using jampack::testing::TempDir;
using jampack::testing::write_bytes;
inline int run(const std::string& command, std::string* output = nullptr, bool with_stderr = true) {
  return jampack::testing::run_command(command, output, with_stderr);
}

using jampack::testing::random_lammps_box;
using jampack::testing::random_snapshot;  // (n, seed): every optional array, tilted

// What each format stores.
struct Stores {
  bool density, periodic;
};
Stores stores(io::Format f) { return {f != io::Format::lammps_dump, f != io::Format::lammps_data}; }

inline void check_same(const Snapshot& a, const Snapshot& b, Stores what) {
  BOOST_TEST((a.box.origin() == b.box.origin()));
  BOOST_TEST((a.box.matrix() == b.box.matrix()));
  BOOST_TEST(a.step == b.step);
  BOOST_TEST(a.time == b.time);
  if (what.periodic) BOOST_TEST((a.periodic == b.periodic));
  const Particles &p = a.particles, &q = b.particles;
  BOOST_TEST(p.id == q.id, boost::test_tools::per_element());
  BOOST_TEST(p.type == q.type, boost::test_tools::per_element());
  BOOST_TEST(p.position == q.position, boost::test_tools::per_element());
  BOOST_TEST(p.radius == q.radius, boost::test_tools::per_element());
  if (what.density) BOOST_TEST(p.density == q.density, boost::test_tools::per_element());
  BOOST_TEST(p.image == q.image, boost::test_tools::per_element());
  BOOST_TEST(p.velocity == q.velocity, boost::test_tools::per_element());
  BOOST_TEST(p.omega == q.omega, boost::test_tools::per_element());
}

inline const io::Format all_formats[] = {io::Format::lammps_dump, io::Format::lammps_data,
                                  io::Format::h5md, io::Format::xyz};
inline const char* extension(io::Format f) {
  switch (f) {
    case io::Format::lammps_dump:
      return ".dump";
    case io::Format::lammps_data:
      return ".data";
    case io::Format::h5md:
      return ".h5";
    case io::Format::xyz:
      return ".xyz";
  }
  return "";
}

inline Provenance test_provenance() {
  Provenance p;
  p.command_line = "test_io \"quoted\" \\ backslash";
  return p;
}

// The InputError message of `f()`, failing the test if there is none.
template <typename F>
inline std::string input_error(F f) {
  return jampack::testing::error_message<InputError>(f);
}
template <typename F>
inline std::string output_error(F f) {
  return jampack::testing::error_message<OutputError>(f);
}

inline const std::string sample_data = JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data";

// A small orthogonal dump with the given header line and atom lines.
inline std::string dump_text(const std::string& atoms_header, const std::vector<std::string>& atom_lines,
                      long count = -1, const std::string& bounds = "0 10\n0 10\n0 10\n",
                      const std::string& box_item = "ITEM: BOX BOUNDS pp pp pp") {
  std::string text = fmt::format(
      "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n{}\n{}\n{}ITEM: ATOMS {}\n",
      count >= 0 ? count : static_cast<long>(atom_lines.size()), box_item, bounds, atoms_header);
  for (const auto& l : atom_lines) text += l + "\n";
  return text;
}

}  // namespace jampack::io_test
