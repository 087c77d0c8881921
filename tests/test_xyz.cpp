// Extended XYZ against ASE, the format's reference implementation (/usr/bin/python3 with
// python3-ase, which tools/setup.sh installs): ASE reads what jampack writes bit for bit, jampack
// reads what ASE writes (chemical symbols, momenta and masses, cells in any orientation), and the
// reader's own rules for species, types and general lattices.
#define BOOST_TEST_MODULE xyz
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include "core/errors.hpp"
#include "core/io/snapshot_io.hpp"
#include "core/io/xyz.hpp"
#include "tests/fixtures.hpp"

using namespace jampack;
namespace fs = std::filesystem;

namespace {

using jampack::testing::contains;
using jampack::testing::read_bytes;
using jampack::testing::TempDir;
using jampack::testing::write_bytes;
int run(const std::string& command, std::string* output = nullptr) {
  return jampack::testing::run_command(command, output);
}
template <typename F>
std::string input_error(F f) {
  return jampack::testing::error_message<InputError>(f);
}

const std::string sample_data = JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data";

// ASE must be importable by /usr/bin/python3; the tests that need it fail (not skip) without it.
void require_ase() {
  std::string output;
  BOOST_REQUIRE_MESSAGE(
      run(fmt::format("'{}' -c 'import ase.io, numpy'", JAMPACK_PYTHON), &output) == 0,
      fmt::format("{} cannot import ase ({}); run tools/setup.sh, which installs python3-ase",
                  JAMPACK_PYTHON, output));
}

// Runs a Python script with /usr/bin/python3, failing the test with its output if it fails.
void run_python(const TempDir& dir, const std::string& script) {
  const std::string path = dir.file("script.py");
  write_bytes(path, script);
  std::string output;
  BOOST_REQUIRE_MESSAGE(run(fmt::format("'{}' '{}'", JAMPACK_PYTHON, path), &output) == 0, output);
}

// Whitespace-separated tokens of a text file, floats as Python's float.hex() writes them.
struct Tokens {
  std::istringstream in;
  explicit Tokens(const std::string& path) : in(read_bytes(path)) {}
  std::string word() {
    std::string w;
    BOOST_REQUIRE(static_cast<bool>(in >> w));
    return w;
  }
  double real() { return std::strtod(word().c_str(), nullptr); }  // hex floats are exact
  long integer() { return std::stol(word()); }
};

Provenance test_provenance() {
  Provenance p;
  p.command_line = "test_xyz";
  return p;
}

// A LAMMPS-form box with large tilts and a few spheres with every optional array.
Snapshot sample_snapshot(std::size_t n, unsigned seed, const Eigen::Vector3d& origin) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Snapshot s;
  s.box = Box::from_lammps(origin(0), origin(0) + 10.5, origin(1), origin(1) + 9.25, origin(2),
                           origin(2) + 11.75, 4.5, -3.75, 4.0);
  s.step = 4200;
  s.time = 0.125;
  s.periodic = {true, true, false};
  Particles& p = s.particles;
  p.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p.id[i] = static_cast<std::int64_t>(7 * i + 3);
    p.type[i] = 1 + static_cast<int>(i % 3);
    const Eigen::Vector3d r = s.box.to_cartesian(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    for (int k = 0; k < 3; ++k) p.position[3 * i + k] = r(k);
    p.radius.push_back(0.4 + 0.2 * u(rng));
    p.density.push_back(2.5);
    for (int k = 0; k < 3; ++k) {
      p.velocity.push_back(u(rng) - 0.5);
      p.omega.push_back(2 * u(rng) - 1);
      p.image.push_back(static_cast<int>(i % 3) - 1);
    }
  }
  return s;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(extended_xyz)

// (a) jampack convert writes an XYZ that ASE reads: species X, cell, pbc and positions bit for bit,
// and the LAMMPS types, ids and velocities in their own columns.
BOOST_AUTO_TEST_CASE(ase_reads_jampack_xyz_bit_for_bit) {
  require_ase();
  TempDir dir;
  const std::string xyz = dir.file("jam.xyz"), out = dir.file("ase.txt");
  std::string output;
  BOOST_REQUIRE_MESSAGE(
      run(fmt::format("'{}' convert '{}' '{}'", JAMPACK_BINARY, sample_data, xyz), &output) == 0,
      output);
  const Snapshot s = io::read_snapshot(sample_data);
  const Particles& p = s.particles;
  BOOST_REQUIRE(p.has_velocity());
  run_python(dir, fmt::format(R"(import ase.io
a = ase.io.read('{}', format='extxyz')
with open('{}', 'w') as f:
    f.write(' '.join(sorted(set(a.get_chemical_symbols()))) + '\n')
    f.write(' '.join('T' if b else 'F' for b in a.pbc) + '\n')
    f.write(' '.join(float(x).hex() for x in a.cell.array.ravel()) + '\n')
    f.write(' '.join(float(x).hex() for x in a.info['Origin']) + '\n')
    f.write('{{}} {{}}\n'.format(a.info['Timestep'], 'type' in a.arrays and 'id' in a.arrays))
    for r, t, i, v in zip(a.positions, a.arrays['type'], a.arrays['id'], a.arrays['velo']):
        f.write(' '.join(float(x).hex() for x in list(r) + list(v)) + ' {{}} {{}}\n'.format(t, i))
)",
                              xyz, out));
  Tokens t(out);
  BOOST_TEST(t.word() == "X");  // the only species
  for (int k = 0; k < 3; ++k) BOOST_TEST(t.word() == (s.periodic[k] ? "T" : "F"));
  // ASE's cell rows are the edge vectors a, b, c: the columns of jampack's H.
  for (int edge = 0; edge < 3; ++edge)
    for (int k = 0; k < 3; ++k) BOOST_TEST(t.real() == s.box.matrix()(k, edge));
  for (int k = 0; k < 3; ++k) BOOST_TEST(t.real() == s.box.origin()(k));
  BOOST_TEST(t.integer() == s.step);
  BOOST_TEST(t.word() == "True");  // type and id columns present
  std::size_t position_misses = 0, velocity_misses = 0, type_misses = 0, id_misses = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int k = 0; k < 3; ++k) position_misses += t.real() != p.position[3 * i + k];
    for (int k = 0; k < 3; ++k) velocity_misses += t.real() != p.velocity[3 * i + k];
    type_misses += t.integer() != p.type[i];
    id_misses += t.integer() != p.id[i];
  }
  BOOST_TEST(position_misses == 0u);
  BOOST_TEST(velocity_misses == 0u);
  BOOST_TEST(type_misses == 0u);
  BOOST_TEST(id_misses == 0u);
  // And jampack reads its own file back to the same types (from the type column).
  BOOST_TEST(io::read_snapshot(xyz).particles.type == p.type, boost::test_tools::per_element());
}

// (b) An ASE file with chemical symbols, masses and momenta: symbols become types in the order of
// first appearance, velocity = momenta / masses, density = mass / (4/3 pi r^3).
BOOST_AUTO_TEST_CASE(jampack_reads_ase_symbols_as_types_in_order_of_appearance) {
  require_ase();
  TempDir dir;
  const std::string xyz = dir.file("ase.xyz"), out = dir.file("expected.txt");
  run_python(dir, fmt::format(R"(import numpy as np, ase, ase.io
a = ase.Atoms('HOHCu', positions=[[1.25, 2.5, 3.75], [4.125, 5.5, 6.0625], [7.0, 8.5, 1.0],
                                   [2.2, 3.3, 4.4]],
              cell=[[10.0, 0, 0], [0, 11.0, 0], [0, 0, 12.0]], pbc=[True, True, False])
a.set_masses([1.5, 16.25, 1.5, 63.5])
a.set_velocities([[0.1, -0.2, 0.3], [0.01, 0.02, -0.03], [-1.0, 0.5, 0.25], [0.7, 0.8, -0.9]])
a.arrays['radius'] = np.array([0.5, 0.625, 0.5, 0.75])
ase.io.write('{}', a, format='extxyz')
b = ase.io.read('{}', format='extxyz')  # the values as written (%16.8f)
with open('{}', 'w') as f:
    for r, v, m, rad in zip(b.positions, b.get_velocities(), b.get_masses(), b.arrays['radius']):
        f.write(' '.join(float(x).hex() for x in list(r) + list(v) + [m, rad]) + '\n')
)",
                              xyz, xyz, out));
  BOOST_TEST_MESSAGE(read_bytes(xyz));
  // Through the command line, as a user converts it.
  const std::string data = dir.file("ase.data");
  std::string output;
  BOOST_REQUIRE_MESSAGE(
      run(fmt::format("'{}' convert '{}' '{}'", JAMPACK_BINARY, xyz, data), &output) == 0, output);
  BOOST_TEST(io::read_snapshot(data).particles.type == std::vector<int>({1, 2, 1, 3}),
             boost::test_tools::per_element());
  // And in the library, with the symbol of each type.
  io::XyzReadInfo info;
  const Snapshot s = io::read_xyz(xyz, {}, &info);
  const Particles& p = s.particles;
  BOOST_TEST(p.type == std::vector<int>({1, 2, 1, 3}), boost::test_tools::per_element());
  BOOST_TEST(info.type_symbols == std::vector<std::string>({"H", "O", "Cu"}),
             boost::test_tools::per_element());
  BOOST_TEST(!info.rotated);
  BOOST_TEST(contains(fmt::format("{}", fmt::join(info.notes(), "\n")), "1 = H, 2 = O, 3 = Cu"));
  BOOST_TEST((s.periodic == std::array<bool, 3>{true, true, false}));
  BOOST_TEST(s.box.lx() == 10.0);
  BOOST_TEST(s.box.ly() == 11.0);
  BOOST_TEST(s.box.lz() == 12.0);
  BOOST_TEST(s.box.is_orthogonal());
  BOOST_REQUIRE(p.has_velocity());
  BOOST_REQUIRE(p.has_density());
  Tokens t(out);
  for (std::size_t i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) BOOST_TEST(p.position[3 * i + k] == t.real());
    // The same IEEE division as ASE's get_velocities(): bit for bit.
    for (int k = 0; k < 3; ++k) BOOST_TEST(p.velocity[3 * i + k] == t.real());
    const double m = t.real(), r = t.real();
    BOOST_TEST(p.radius[i] == r);
    BOOST_TEST(p.density[i] == m / (4.0 / 3.0 * std::numbers::pi * r * r * r),
               boost::test_tools::tolerance(1e-15));
  }
}

// (c) A general lattice: a LAMMPS box and its spheres turned by a known rotation Q (ASE turns the
// cell, numpy the positions, velo and omega) read back as the unturned box and spheres. Bound:
// 1e-12 of the largest edge for edges, tilts and positions (of the largest speed for velocities),
// 1e-12 for R = Q^T; the errors are a few ulps (about 1e-15), printed by the test.
BOOST_AUTO_TEST_CASE(general_lattice_is_rotated_into_lammps_form) {
  require_ase();
  TempDir dir;
  const std::string lammps_form = dir.file("lammps_form.xyz"), turned = dir.file("turned.xyz"),
                    out = dir.file("expected.txt");
  const Snapshot original = sample_snapshot(50, 5, Eigen::Vector3d::Zero());
  io::write_snapshot(lammps_form, original, test_provenance());
  run_python(dir, fmt::format(R"(import numpy as np, ase.io
a = ase.io.read('{}', format='extxyz')
Q, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))
if np.linalg.det(Q) < 0:
    Q[:, 0] = -Q[:, 0]
a.set_cell(a.cell.array @ Q.T)  # rows a, b, c -> Q a, Q b, Q c
a.positions = a.positions @ Q.T
for key in ('velo', 'omega'):
    a.arrays[key] = a.arrays[key] @ Q.T
ase.io.write('{}', a, format='extxyz')
b = ase.io.read('{}', format='extxyz')  # the values as written (%16.8f)
with open('{}', 'w') as f:
    f.write(' '.join(float(x).hex() for x in Q.T.ravel()) + '\n')  # R = Q^T, row by row
    for r, v, w in zip(b.positions @ Q, b.arrays['velo'] @ Q, b.arrays['omega'] @ Q):
        f.write(' '.join(float(x).hex() for x in list(r) + list(v) + list(w)) + '\n')
)",
                              lammps_form, turned, turned, out));
  io::XyzReadInfo info;
  const Snapshot s = io::read_xyz(turned, {}, &info);
  BOOST_REQUIRE(info.rotated);
  const double tol = 1e-12;
  const double edge = original.box.max_edge();
  Tokens t(out);
  double worst_rotation = 0, worst_box = 0, worst_position = 0, worst_velocity = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      worst_rotation = std::max(worst_rotation, std::abs(info.rotation(i, k) - t.real()));
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      worst_box = std::max(worst_box, std::abs(s.box.matrix()(i, k) - original.box.matrix()(i, k)));
  BOOST_TEST(worst_rotation <= tol);
  BOOST_TEST(worst_box <= tol * edge);
  BOOST_TEST((s.box.origin() == Eigen::Vector3d::Zero()));
  const Particles &p = s.particles, &q = original.particles;
  BOOST_REQUIRE(p.size() == q.size());
  BOOST_TEST(p.type == q.type, boost::test_tools::per_element());
  BOOST_TEST(p.id == q.id, boost::test_tools::per_element());
  BOOST_TEST(p.image == q.image, boost::test_tools::per_element());
  double speed = 0;
  for (double v : q.velocity) speed = std::max(speed, std::abs(v));
  for (double w : q.omega) speed = std::max(speed, std::abs(w));
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      worst_position = std::max(worst_position, std::abs(p.position[3 * i + k] - t.real()));
    for (int k = 0; k < 3; ++k)
      worst_velocity = std::max(worst_velocity, std::abs(p.velocity[3 * i + k] - t.real()));
    for (int k = 0; k < 3; ++k)
      worst_velocity = std::max(worst_velocity, std::abs(p.omega[3 * i + k] - t.real()));
  }
  BOOST_TEST(worst_position <= tol * edge);
  BOOST_TEST(worst_velocity <= tol * speed);
  BOOST_TEST_MESSAGE(fmt::format(
      "general lattice: R off Q^T by {:.2e}, box off by {:.2e} of the largest edge, positions by "
      "{:.2e}, velocities by {:.2e} of the largest speed",
      worst_rotation, worst_box / edge, worst_position / edge, worst_velocity / speed));
  // The rotation is stated for provenance.
  const std::string notes = fmt::format("{}", fmt::join(info.notes(), "\n"));
  BOOST_TEST(contains(notes, "xyz_rotation = [["));
  BOOST_TEST(contains(notes, "xyz_lattice = [["));
  // And the command line converts the file, recording the rotation in what it writes (the data
  // file's # provenance lines; sq, coord, rdf, nve and forces too: Snapshot::reader_notes).
  std::string output;
  BOOST_CHECK_MESSAGE(
      run(fmt::format("'{}' convert '{}' '{}'", JAMPACK_BINARY, turned, dir.file("turned.data")),
          &output) == 0,
      output);
  const std::string written = read_bytes(dir.file("turned.data"));
  BOOST_TEST(contains(written, "xyz_rotation = [["), written.substr(0, 600));
}

// (d) A left-handed lattice (the same box mirrored through the x-y plane by ASE) is refused: no
// rotation makes it right-handed. The message names the file, the line and the Lattice.
BOOST_AUTO_TEST_CASE(left_handed_lattice_is_refused_naming_the_file) {
  require_ase();
  TempDir dir;
  const std::string lammps_form = dir.file("lammps_form.xyz"), mirrored = dir.file("mirrored.xyz");
  io::write_snapshot(lammps_form, sample_snapshot(5, 6, Eigen::Vector3d::Zero()),
                     test_provenance());
  run_python(dir, fmt::format(R"(import numpy as np, ase.io
a = ase.io.read('{}', format='extxyz')
M = np.diag([1.0, 1.0, -1.0])
a.set_cell(a.cell.array @ M)
a.positions = a.positions @ M
ase.io.write('{}', a, format='extxyz')
)",
                              lammps_form, mirrored));
  const std::string message = input_error([&] { io::read_snapshot(mirrored); });
  BOOST_TEST(contains(message, mirrored + ":2 (Lattice): Lattice=\""));
  BOOST_TEST(contains(message, "left-handed"));
  std::string output;
  BOOST_TEST(run(fmt::format("'{}' convert '{}' '{}'", JAMPACK_BINARY, mirrored,
                             dir.file("mirrored.data")),
                 &output) == 2);
  BOOST_TEST(contains(output, mirrored));
  BOOST_TEST(contains(output, "left-handed"));
  BOOST_TEST(!fs::exists(dir.file("mirrored.data")));
}

// Without ASE: the rules of the reader.

BOOST_AUTO_TEST_CASE(integer_species_of_older_jampack_files_are_the_types) {
  TempDir dir;
  const std::string xyz = dir.file("old.xyz");
  write_bytes(xyz,
              "3\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:id:I:1\n"
              "2 0 0 0 1\n1 1 1 1 2\n5 2 2 2 3\n");
  io::XyzReadInfo info;
  const Snapshot s = io::read_xyz(xyz, {}, &info);
  BOOST_TEST(s.particles.type == std::vector<int>({2, 1, 5}), boost::test_tools::per_element());
  BOOST_TEST(info.type_symbols.empty());
  // A type column wins over species, whose names are recorded per type.
  write_bytes(xyz,
              "3\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:type:I:1\n"
              "large 0 0 0 2\nsmall 1 1 1 1\nlarge 2 2 2 2\n");
  const Snapshot t = io::read_xyz(xyz, {}, &info);
  BOOST_TEST(t.particles.type == std::vector<int>({2, 1, 2}), boost::test_tools::per_element());
  BOOST_TEST(info.type_symbols == std::vector<std::string>({"small", "large"}),
             boost::test_tools::per_element());
  // Symbols and integers do not mix.
  write_bytes(
      xyz, "2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3\nH 0 0 0\n2 1 1 1\n");
  const std::string message = input_error([&] { io::read_snapshot(xyz); });
  BOOST_TEST(contains(message, xyz + ":4: expected a species symbol or name, as on line 3"));
}

BOOST_AUTO_TEST_CASE(momenta_need_masses_unless_the_species_is_x) {
  TempDir dir;
  const std::string xyz = dir.file("momenta.xyz");
  // X has mass 1 in ASE: momenta are the velocities.
  write_bytes(xyz,
              "1\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:momenta:R:3\n"
              "X 0 0 0 0.5 0.25 -2\n");
  const Snapshot s = io::read_snapshot(xyz);
  BOOST_TEST(s.particles.velocity == std::vector<double>({0.5, 0.25, -2}),
             boost::test_tools::per_element());
  write_bytes(xyz,
              "1\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:momenta:R:3\n"
              "Cu 0 0 0 0.5 0.25 -2\n");
  const std::string message = input_error([&] { io::read_snapshot(xyz); });
  BOOST_TEST(contains(message, xyz + ": momenta:R:3 without masses:R:1"));
}

BOOST_AUTO_TEST_CASE(lattice_turned_half_a_turn_reads_exactly) {
  // a = -x, b = -y: right-handed, turned by R = diag(-1, -1, 1) about the Origin, exactly.
  TempDir dir;
  const std::string xyz = dir.file("half_turn.xyz");
  write_bytes(xyz,
              "1\nLattice=\"-4 0 0 0 -5 0 0 0 6\" Origin=\"1 2 3\" "
              "Properties=species:S:1:pos:R:3:velo:R:3\nX -0.5 -1.25 4 1 2 3\n");
  io::XyzReadInfo info;
  const Snapshot s = io::read_xyz(xyz, {}, &info);
  BOOST_TEST(info.rotated);
  BOOST_TEST((info.rotation == Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()));
  BOOST_TEST((s.box.matrix() == Eigen::Vector3d(4, 5, 6).asDiagonal().toDenseMatrix()));
  BOOST_TEST((s.box.origin() == Eigen::Vector3d(1, 2, 3)));
  BOOST_TEST(s.particles.position == std::vector<double>({2.5, 5.25, 4}),
             boost::test_tools::per_element());
  BOOST_TEST(s.particles.velocity == std::vector<double>({-1, -2, 3}),
             boost::test_tools::per_element());
  // A flat lattice is refused.
  write_bytes(xyz, "1\nLattice=\"4 0 0 8 0 0 0 0 6\" Properties=species:S:1:pos:R:3\nX 0 0 0\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(xyz); }), xyz + ":2 (Lattice)"));
}

BOOST_AUTO_TEST_SUITE_END()
