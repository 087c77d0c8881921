// Bad input, unbounded requests and faults, as a user meets them: each case is a defect that was
// found (issue 17) and now gets a clear refusal with the documented exit status (README.md, "Exit
// statuses"; app/exit_codes.hpp), names the file, field or option, and leaves existing outputs
// and no temporaries behind.
#define BOOST_TEST_MODULE hardening
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <string>
#include <vector>

#include "compare/contacts_compare.hpp"
#include "core/box.hpp"
#include "core/contact_forces.hpp"
#include "core/qvectors.hpp"
#include "fast/structure_factor.hpp"
#include "reference/structure_factor.hpp"
#include "sim/scene_forces.hpp"
#include "core/errors.hpp"
#include "core/io/isolated_read.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"
#include "tests/fixtures.hpp"

using namespace jampack;
using namespace jampack::testing;

namespace {

const std::string packing = std::string(JAMPACK_SOURCE_DIR) + "/tests/data/jam_N1000_mus0.3.data";
const std::string case_mus03 = std::string(JAMPACK_SOURCE_DIR) + "/cases/jam_mus0.3.toml";
const std::string case_all03 = std::string(JAMPACK_SOURCE_DIR) + "/cases/jam_all0.3.toml";

constexpr int exit_input = 2, exit_numerical = 3, exit_resource = 4, exit_output = 6, exit_usage = 64;


// A LAMMPS data file (atom_style sphere) with unit spheres at the given positions in a 10^3 box.
std::string data_file(const std::vector<std::array<double, 3>>& positions, const std::string& header_extra = "",
                      const std::string& tail = "") {
  std::string s = "LAMMPS data file\n\n" + fmt::format("{} atoms\n1 atom types\n", positions.size()) +
                  "0 10 xlo xhi\n0 10 ylo yhi\n0 10 zlo zhi\n" + header_extra + "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < positions.size(); ++i)
    s += fmt::format("{} 1 1 1.909859317102744 {} {} {}\n", i + 1, positions[i][0], positions[i][1],
                     positions[i][2]);
  return s + tail;
}

// No PATH.tmp is left in the directory of `path`.
bool no_temporaries(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".tmp") return false;
  return true;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(hardening)

// ---- 1. A full disk (or a file-size limit) while writing: exit 4, the old file intact -------

BOOST_AUTO_TEST_CASE(a_full_disk_is_a_clear_resource_error_and_keeps_the_previous_file) {
  TempDir tmp("jampack_hardening");
  for (const std::string name : {"c.h5", "c.data", "c.dump.gz", "c.xyz"}) {
    const std::string out = tmp / name;
    write_bytes(out, "precious\n");
    // ulimit -f: at most 16 kB per file (the N = 1000 packing needs ~60-120 kB in each format).
    const CommandResult r =
        run_shell(fmt::format("ulimit -f 16; {} convert {} {}", JAMPACK_BINARY, packing, out));
    BOOST_TEST_MESSAGE(name << ": " << r.output);
    BOOST_TEST(r.signal == 0);  // no crash in HDF5's exit handler after a failed write
    BOOST_TEST(r.status == exit_resource);
    BOOST_TEST(contains(r.output, "File too large"));
    BOOST_TEST(read_bytes(out) == "precious\n");
    BOOST_TEST(no_temporaries(tmp.path.string()));
  }
  // A CSV output of sq as well.
  const std::string csv = tmp / "sq.csv";
  write_bytes(csv, "precious\n");
  const CommandResult r = run_shell(fmt::format("ulimit -f 1; {} sq {} --dq 0.05 -o {} --check 0",
                                                JAMPACK_BINARY, packing, csv));
  BOOST_TEST_MESSAGE(r.output);
  BOOST_TEST(r.status == exit_resource);
  BOOST_TEST(read_bytes(csv) == "precious\n");
  BOOST_TEST(no_temporaries(tmp.path.string()));
}

BOOST_AUTO_TEST_CASE(a_really_full_file_system_when_one_can_be_mounted) {
  // A 256 kB tmpfs, filled but for 64 kB: the device is full, not a process limit (ENOSPC). Needs
  // root (mount); elsewhere the ulimit test above covers the same code path with EFBIG.
  TempDir tmp("jampack_hardening");
  const std::string mnt = tmp / "small";
  fs::create_directories(mnt);
  if (run_shell(fmt::format("mount -t tmpfs -o size=256k tmpfs '{}'", mnt)).status != 0) {
    BOOST_TEST_MESSAGE("not root: the tmpfs part of the full-disk test is not run");
    return;
  }
  struct Unmount {
    std::string m;
    ~Unmount() { run_shell(fmt::format("umount '{}'", m)); }
  } unmount{mnt};
  BOOST_REQUIRE(run_shell(fmt::format("dd if=/dev/zero of='{}/filler' bs=1k count=192", mnt)).status == 0);
  const std::string out = mnt + "/c.h5";
  write_bytes(out, "precious\n");
  const CommandResult r = run_jampack(fmt::format("convert {} {}", packing, out));
  BOOST_TEST_MESSAGE(r.output);
  BOOST_TEST(r.signal == 0);
  BOOST_TEST(r.status == exit_resource);
  BOOST_TEST(contains(r.output, "No space left on device"));
  BOOST_TEST(read_bytes(out) == "precious\n");
  BOOST_TEST(no_temporaries(mnt));
}

BOOST_AUTO_TEST_CASE(an_unwritable_output_is_an_output_error_named_before_any_work) {
  TempDir tmp("jampack_hardening");
  const auto t0 = std::chrono::steady_clock::now();
  CommandResult r = run_jampack(fmt::format("nve {} --case {} --steps 100000000 -o {}", packing,
                                            case_mus03, tmp / "missing_dir/x.h5"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST_MESSAGE(r.output);
  BOOST_TEST(r.status == exit_output);
  BOOST_TEST(contains(r.output, "missing_dir"));
  BOOST_TEST(seconds < 20);  // refused before the 1e8 steps, not after
  // sq --plot into a missing directory: nothing written at all, no traceback.
  r = run_jampack(fmt::format("sq {} -o {} --plot {}", packing, tmp / "sq.csv", tmp / "missing_dir/p.png"));
  BOOST_TEST(r.status == exit_output);
  BOOST_TEST(!fs::exists(tmp / "sq.csv"));
  BOOST_TEST(!contains(r.output, "Traceback"));
  // A read-only directory (root may write anywhere: then only the directory-is-a-file case).
  r = run_jampack(fmt::format("sq {} -o {}", packing, tmp.path.string()));
  BOOST_TEST(r.status == exit_output);
  BOOST_TEST(contains(r.output, "is a directory"));
  // A text output of a scene with springs is refused before the run.
  r = run_jampack(fmt::format("nve {} --case {} --steps 10 -o {}", packing, case_mus03, tmp / "x.data"));
  BOOST_TEST(r.status == exit_usage);
  BOOST_TEST(contains(r.output, "H5MD"));
  BOOST_TEST(!fs::exists(tmp / "x.data"));
}

// Two runs into one directory would interleave their thermo rows and snapshot frames: the second
// is refused (output error) while the first holds the directory, naming the holder's pid; the
// lock goes with its holder.
BOOST_AUTO_TEST_CASE(a_run_directory_in_use_is_refused) {
  TempDir tmp("jampack_hardening");
  write_bytes(tmp / "case.toml", frictional_scene() + "[initial]\nfile = \"" + packing +
                                     "\"\n[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 20\n"
                                     "[output]\nthermo_every = 10\n");
  const std::string dir = tmp / "out";
  fs::create_directory(dir);
  {
    const io::DirectoryLock held(dir, "-o");  // this process stands in for a run in progress
    const CommandResult r = run_jampack(fmt::format("run {} -o {} --no-check", tmp / "case.toml", dir));
    BOOST_TEST_MESSAGE(r.output);
    BOOST_TEST(r.status == exit_output);
    BOOST_TEST(contains(r.output, fmt::format("another jampack command (pid {})", ::getpid())));
    BOOST_TEST(!fs::exists(fs::path(dir) / "thermo.csv"));  // refused before anything was written
  }
  const CommandResult r = run_jampack(fmt::format("run {} -o {} --no-check", tmp / "case.toml", dir));
  BOOST_TEST(r.status == 0, r.output);
  BOOST_TEST(fs::exists(fs::path(dir) / "final.data"));
}

// ---- 2. Sizes claimed by an input are checked before they are allocated ----------------------

BOOST_AUTO_TEST_CASE(claimed_sizes_are_not_trusted) {
  TempDir tmp("jampack_hardening");
  const std::string data = tmp / "small.data";
  write_bytes(data, data_file({{1, 1, 1}, {3, 3, 3}, {5, 5, 5}}));
  // A gzip file whose ISIZE says 4 GB, and a truncated one: refused as corrupt, and under a 1 GB
  // address-space limit (the reader used to allocate the ISIZE, up to 4 GB, first).
  BOOST_REQUIRE(run_shell(fmt::format("gzip -kf '{}'", data)).status == 0);
  std::string gz = read_bytes(data + ".gz");
  const std::string bad_isize = tmp / "isize.data.gz", truncated = tmp / "truncated.data.gz";
  std::string patched = gz;
  for (int k = 1; k <= 4; ++k) patched[patched.size() - k] = '\xff';
  write_bytes(bad_isize, patched);
  write_bytes(truncated, gz.substr(0, gz.size() / 2));
  // Under AddressSanitizer the limit cannot be set (its shadow memory needs terabytes of address
  // space): the same refusals are asserted without it (ASan's allocator reports a 4 GB request).
#if defined(__SANITIZE_ADDRESS__)
  const std::string limit = "";
#else
  const std::string limit = "ulimit -v 1000000; ";
#endif
  for (const std::string& f : {bad_isize, truncated}) {
    const CommandResult r =
        run_shell(fmt::format("{}{} convert {} {}", limit, JAMPACK_BINARY, f, tmp / "o.h5"));
    BOOST_TEST_MESSAGE(r.output);
    BOOST_TEST(r.status == exit_input);
    BOOST_TEST(contains(r.output, f));
    BOOST_TEST(contains(r.output, "gzip"));
  }
  // A data header claiming 1e10 atoms: more than memory -> 4; 5000 atoms in a small file -> 2.
  const std::string huge = tmp / "huge.data";
  std::string text = data_file({{1, 1, 1}});
  text.replace(text.find("1 atoms"), 7, "10000000000 atoms");
  write_bytes(huge, text);
  CommandResult r = run_jampack(fmt::format("convert {} {}", huge, tmp / "o.h5"));
  BOOST_TEST_MESSAGE(r.output);
  BOOST_TEST(r.status == exit_resource);
  BOOST_TEST(contains(r.output, "huge.data"));
  BOOST_TEST(contains(r.output, "10000000000 atoms"));
  text.replace(text.find("10000000000 atoms"), 17, "5000 atoms");
  write_bytes(huge, text);
  r = run_jampack(fmt::format("convert {} {}", huge, tmp / "o.h5"));
  BOOST_TEST(r.status == exit_input);
  BOOST_TEST(contains(r.output, "5000 atoms"));
  // An H5MD position dataset of shape (1, 1e10, 3) (chunked, nothing stored): refused, exit 4.
  const std::string h5 = tmp / "claim.h5";
  BOOST_REQUIRE(run_jampack(fmt::format("convert {} {}", data, h5)).status == 0);
  const CommandResult py = run_shell(fmt::format(
      "{} -c \"import h5py; f = h5py.File('{}', 'r+'); g = f['particles/all/position']; "
      "del g['value']; g.create_dataset('value', shape=(1, 10**10, 3), dtype='f8', "
      "chunks=(1, 1024, 3)); f.close()\"",
      JAMPACK_PYTHON, h5));
  BOOST_REQUIRE_MESSAGE(py.status == 0, py.output);
  r = run_jampack(fmt::format("convert {} {}", h5, tmp / "o.data"));
  BOOST_TEST_MESSAGE(r.output);
  BOOST_TEST(r.status == exit_resource);
  BOOST_TEST(contains(r.output, "claim.h5"));
  BOOST_TEST(contains(r.output, "[10000000000][3]"));
}

// ---- 3. q ranges: estimated before the vectors are made; an empty set is an error ------------

BOOST_AUTO_TEST_CASE(absurd_q_ranges_are_refused_at_once) {
  TempDir tmp("jampack_hardening");
  for (const std::string qmax : {"1e6", "1e300"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const CommandResult r = run_jampack(fmt::format("sq {} --qmax {} -o {}", packing, qmax, tmp / "s.csv"));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    BOOST_TEST_MESSAGE(r.output);
    BOOST_TEST(r.status == exit_resource);
    BOOST_TEST(contains(r.output, "--fold"));
    BOOST_TEST(seconds < 10);  // refused from the estimate, before any vector is made
  }
  for (const std::string args : {"--qmax 0.1", "--fold 1000"}) {
    const CommandResult r = run_jampack(fmt::format("sq {} {} -o {}", packing, args, tmp / "s.csv"));
    BOOST_TEST_MESSAGE(r.output);
    BOOST_TEST(r.status == exit_usage);  // an empty vector set is an error, not an empty result
    BOOST_TEST(contains(r.output, "no wavevector"));
    BOOST_TEST(!fs::exists(tmp / "s.csv"));
  }
}

// ---- 4. LAMMPS data headers: a line that starts with a letter is not the end of the header ----

BOOST_AUTO_TEST_CASE(malformed_data_header_and_section_lines_are_named) {
  TempDir tmp("jampack_hardening");
  const std::vector<std::array<double, 3>> three{{1, 1, 1}, {3, 3, 3}, {5, 5, 5}};
  struct Case {
    std::string name, text, expect;
  };
  std::string nan_bounds = data_file(three);
  std::string nan_atom = data_file({{1, 1, 1}, {3, 3, 3}});
  nan_atom.replace(nan_atom.find("3 3 3"), 5, "nan 3 3");
  nan_bounds.replace(nan_bounds.find("0 10 ylo yhi"), 12, "nan 4.4 ylo yhi");
  const std::vector<Case> cases{
      {"nan_bounds", nan_bounds, "not a finite number"},
      {"nan_tilt", data_file(three, "nan 0 0 xy xz yz\n"), "not a finite number"},
      {"typo_header", data_file(three, "Velocites\n"), "unknown section keyword 'Velocites'"},
      {"typo_section", data_file(three, "", "\nVelocites\n\n1 0 0 0 0 0 0\n2 0 0 0 0 0 0\n3 0 0 0 0 0 0\n"),
       "unknown section keyword 'Velocites'"},
      {"nan_atom", nan_atom, "not a finite number"},
  };
  for (const auto& c : cases) {
    const std::string f = tmp / (c.name + ".data");
    write_bytes(f, c.text);
    const CommandResult r = run_jampack(fmt::format("convert {} {}", f, tmp / "o.h5"));
    BOOST_TEST_MESSAGE(c.name << ": " << r.output);
    BOOST_TEST(r.status == exit_input, c.name);
    BOOST_TEST(contains(r.output, c.name + ".data:"), c.name);  // FILE:LINE
    BOOST_TEST(contains(r.output, c.expect), c.name);
  }
}

// ---- 5, 8, 9. Command-line values: out of range, invalid, unknown ----------------------------

BOOST_AUTO_TEST_CASE(command_line_values_outside_their_range_are_usage_errors) {
  TempDir tmp("jampack_hardening");
  const std::string big = "99999999999999999999";
  const std::vector<std::string> bad{
      fmt::format("nve {} --case {} --steps {} -o {}", packing, case_mus03, big, tmp / "x.h5"),
      fmt::format("sq {} --frame {} -o {}", packing, big, tmp / "s.csv"),
      fmt::format("convert {} {} --frame {}", packing, tmp / "x.h5", big),
      fmt::format("sq {} --qmax 0 -o {}", packing, tmp / "s.csv"),
      fmt::format("sq {} --qmax nan -o {}", packing, tmp / "s.csv"),
      fmt::format("sq {} --dq 0 -o {}", packing, tmp / "s.csv"),
      fmt::format("sq {} --max-memory 0 -o {}", packing, tmp / "s.csv"),
      fmt::format("sq {} --threads -1 -o {}", packing, tmp / "s.csv"),
      fmt::format("sq {} --threads 0 -o {}", packing, tmp / "s.csv"),
      fmt::format("sq {} --tol -1 -o {}", packing, tmp / "s.csv"),
      fmt::format("sq {} --fold 0 -o {}", packing, tmp / "s.csv"),
      fmt::format("nve {} --case {} --steps 1 --skin -1 -o {}", packing, case_mus03, tmp / "x.h5"),
      fmt::format("nve {} --case {} --steps 1 --threads -1 -o {}", packing, case_mus03, tmp / "x.h5"),
      fmt::format("forces {} --case {} --kernel quick -o {}", packing, case_mus03, tmp / "f.csv"),
      fmt::format("sq {} --unknown-option -o {}", packing, tmp / "s.csv"),
      fmt::format("sq {} --method magic -o {}", packing, tmp / "s.csv"),
  };
  for (const auto& args : bad) {
    const auto t0 = std::chrono::steady_clock::now();
    const CommandResult r = run_jampack(args);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    BOOST_TEST_MESSAGE(args << " -> " << r.status << ": " << r.output);
    BOOST_TEST(r.status == exit_usage, args);
    BOOST_TEST(seconds < 10, args);
  }
  BOOST_TEST(fs::is_empty(tmp.path));
  const CommandResult r = run_jampack("frobnicate x");
  BOOST_TEST(r.status == exit_usage);
  BOOST_TEST(contains(r.output, "unknown subcommand 'frobnicate'"));
  BOOST_TEST(contains(r.output, "sq"));
  BOOST_TEST(run_jampack("--help").status == 0);
  BOOST_TEST(run_jampack("--version").status == 0);
}

// ---- 7. Coincident centres: an input error naming both ids, never a NaN with exit 0 ----------

BOOST_AUTO_TEST_CASE(coincident_centres_are_named_not_reported_as_nan) {
  TempDir tmp("jampack_hardening");
  const std::string f = tmp / "same.data";
  write_bytes(f, data_file({{1, 1, 1}, {4, 4, 4}, {4, 4, 4}, {7, 7, 7}}));
  for (const std::string kernel : {"reference", "fast"}) {
    const CommandResult r =
        run_jampack(fmt::format("forces {} --case {} --kernel {} -o {}", f, case_mus03, kernel, tmp / "f.csv"));
    BOOST_TEST_MESSAGE(r.output);
    BOOST_TEST(r.status == exit_input);
    BOOST_TEST(contains(r.output, "id 2 and id 3"));
    BOOST_TEST(!fs::exists(tmp / "f.csv"));
  }
  const CommandResult r = run_jampack(
      fmt::format("nve {} --case {} --steps 5 --no-check -o {}", f, case_mus03, tmp / "n.h5"));
  BOOST_TEST(r.status == exit_input);
  BOOST_TEST(contains(r.output, "id 2 and id 3"));
  BOOST_TEST(!contains(r.output, "reduce dt"));
}

// ---- 8. Silent acceptance: duplicate ids, absurd coordinates, illegal tilts, another scene ----

BOOST_AUTO_TEST_CASE(duplicate_ids_and_absurd_coordinates_are_refused) {
  TempDir tmp("jampack_hardening");
  std::string text = data_file({{1, 1, 1}, {3, 3, 3}, {5, 5, 5}});
  std::string dup = text;
  dup.replace(dup.find("\n3 1 1"), 6, "\n2 1 1");
  write_bytes(tmp / "dup.data", dup);
  CommandResult r = run_jampack(fmt::format("convert {} {}", tmp / "dup.data", tmp / "o.h5"));
  BOOST_TEST(r.status == exit_input);
  BOOST_TEST(contains(r.output, "particle id 2 appears more than once"));
  std::string far = text;
  far.replace(far.find("5 5 5"), 5, "1e308 5 5");
  write_bytes(tmp / "far.data", far);
  r = run_jampack(fmt::format("convert {} {}", tmp / "far.data", tmp / "o.h5"));
  BOOST_TEST(r.status == exit_input);
  BOOST_TEST(contains(r.output, "particle id 3"));
  BOOST_TEST(contains(r.output, "cell lengths"));
  BOOST_TEST(!fs::exists(tmp / "o.h5"));
}

BOOST_AUTO_TEST_CASE(a_tilt_beyond_lammps_limits_is_written_as_the_reduced_cell) {
  // xy = 0.8 lx, xz = -0.7 lx, yz = 0.6 ly: the same lattice with |tilts| <= half the edges, image
  // flags changed so that every unwrapped position r + H n is kept.
  const Box wide = Box::from_lammps(0, 10, 0, 10, 0, 10, 8, -7, 6);
  BOOST_REQUIRE(!wide.tilt_problem().empty());
  Eigen::Matrix3i M;
  const Box reduced = wide.reduced(&M);
  BOOST_TEST(reduced.tilt_problem().empty());
  BOOST_TEST((reduced.matrix() * M.cast<double>() - wide.matrix()).cwiseAbs().maxCoeff() <= 1e-14);
  BOOST_TEST(std::abs(reduced.volume() - wide.volume()) <= 1e-12 * wide.volume());
  TempDir tmp("jampack_hardening");
  std::string text = "LAMMPS data file\n\n3 atoms\n1 atom types\n0 10 xlo xhi\n0 10 ylo yhi\n"
                     "0 10 zlo zhi\n8 -7 6 xy xz yz\n\nAtoms # sphere\n\n"
                     "1 1 1 1 2 3 4 0 0 0\n2 1 1 1 9 9 9 1 -1 2\n3 1 1 1 15 2 8 -2 3 -1\n";
  write_bytes(tmp / "wide.data", text);
  const CommandResult r = run_jampack(fmt::format("convert {} {}", tmp / "wide.data", tmp / "reduced.data"));
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const Snapshot a = io::read_snapshot(tmp / "wide.data"), b = io::read_snapshot(tmp / "reduced.data");
  BOOST_TEST(b.box.tilt_problem().empty());
  BOOST_TEST(contains(read_bytes(tmp / "reduced.data"), "box reduced to LAMMPS's tilt limits"));
  for (std::size_t i = 0; i < 3; ++i) {
    const auto unwrapped = [&](const Snapshot& s) {
      const Eigen::Vector3d r(s.particles.position[3 * i], s.particles.position[3 * i + 1],
                              s.particles.position[3 * i + 2]);
      const Eigen::Vector3i n(s.particles.image[3 * i], s.particles.image[3 * i + 1],
                              s.particles.image[3 * i + 2]);
      return Eigen::Vector3d(r + s.box.matrix() * n.cast<double>());
    };
    BOOST_TEST((unwrapped(a) - unwrapped(b)).norm() <= 1e-12);
  }
  // LAMMPS itself reads the written file (it refuses the original: "Triclinic box skew is too large").
  if (run_shell("command -v lmp").status != 0) {
    BOOST_TEST_MESSAGE("lmp not installed: the LAMMPS read of the reduced file is not checked");
    return;
  }
  write_bytes(tmp / "in.read", "units lj\natom_style sphere\nboundary p p p\nread_data reduced.data\nrun 0\n");
  const CommandResult l =
      run_shell(fmt::format("cd '{}' && lmp -in in.read -log none -screen none", tmp.path.string()));
  BOOST_TEST_MESSAGE(l.output);
  BOOST_TEST(l.status == 0);
  write_bytes(tmp / "in.wide", "units lj\natom_style sphere\nboundary p p p\nread_data wide.data\nrun 0\n");
  BOOST_TEST(run_shell(fmt::format("cd '{}' && lmp -in in.wide -log none -screen none", tmp.path.string())).status != 0);
}

BOOST_AUTO_TEST_CASE(a_run_is_not_continued_under_another_scene) {
  TempDir tmp("jampack_hardening");
  const std::string state = tmp / "state.h5";
  BOOST_REQUIRE(run_jampack(fmt::format("nve {} --case {} --steps 3 --no-check -o {}", packing,
                                        case_mus03, state)).status == 0);
  const CommandResult other = run_jampack(
      fmt::format("nve {} --case {} --steps 3 --no-check -o {}", state, case_all03, tmp / "next.h5"));
  BOOST_TEST_MESSAGE(other.output);
  BOOST_TEST(other.status == exit_input);
  BOOST_TEST(contains(other.output, "another scene"));
  BOOST_TEST(contains(other.output, "[interaction]"));
  BOOST_TEST(!fs::exists(tmp / "next.h5"));
  // The same scene continues.
  BOOST_TEST(run_jampack(fmt::format("nve {} --case {} --steps 3 --no-check -o {}", state, case_mus03,
                                     tmp / "next.h5")).status == 0);
}

// ---- 9. Signals: the temporaries of an interrupted write are removed -------------------------

BOOST_AUTO_TEST_CASE(a_signal_during_a_write_leaves_no_temporary) {
  TempDir tmp("jampack_hardening");
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    const std::string path = tmp / fmt::format("out{}.h5", sig);
    const pid_t child = fork();
    BOOST_REQUIRE(child >= 0);
    if (child == 0) {
      io::install_signal_cleanup();
      io::TemporaryOutput t(path);
      write_bytes(t.temporary(), "half a file");
      ::raise(sig);
      _exit(0);  // not reached
    }
    int status = 0;
    waitpid(child, &status, 0);
    BOOST_TEST(WIFSIGNALED(status));
    BOOST_TEST(WTERMSIG(status) == sig);
    BOOST_TEST(!fs::exists(path + ".tmp"));
    BOOST_TEST(!fs::exists(path));
  }
}

// ---- Kernels: the dumb inputs the readers are tested with (N = 0, N = 1, delta = 0, NaN) -------

BOOST_AUTO_TEST_CASE(structure_factor_kernels_on_zero_and_one_particle) {
  const Box box = Box::from_lammps(0, 7, 0, 8, 0, 9, 1.5, -2, 1);
  const QVectorSet set = half_space_vectors(box, 4.0);
  BOOST_REQUIRE(set.size() > 50);
  // One particle: |exp(-i q.r)|^2 / 1 = 1 for every q, whatever its position.
  Particles one;
  one.resize(1);
  one.position = {3.3, -1.7, 25.0};
  const FractionalPoints p1 = fractional_points(box, one);
  const std::vector<double> ref = reference::structure_factor(p1, set);
  fast::SqOptions o;
  o.tol = 1e-9;
  const std::vector<double> fst = fast::structure_factor(p1, set, o);
  for (std::size_t i = 0; i < set.size(); ++i) {
    BOOST_TEST(std::abs(ref[i] - 1.0) <= 1e-13);
    BOOST_TEST(std::abs(fst[i] - 1.0) <= 1e-9);
  }
  // No particle: S is not defined (|0|^2 / 0); both kernels refuse rather than return NaN.
  const FractionalPoints none = fractional_points(box, Particles{});
  BOOST_CHECK_THROW(reference::structure_factor(none, set), InputError);
  BOOST_CHECK_THROW(fast::structure_factor(none, set, o), InputError);
}

BOOST_AUTO_TEST_CASE(contact_kernels_on_zero_one_touching_and_nan) {
  const Box box = Box::from_lammps(0, 6, 0, 6, 0, 6, 0.5, 0, 0);
  InteractionParams law;  // the paper's frictional law: springs, torques
  law.tangential = Tangential::linear_history;
  law.kt = 2.0 / 7.0;
  law.xgamma_t = 0.5;
  law.mu_s = 0.3;
  const auto evaluate = [&](const std::string& kernel, const Particles& p, ContactForces& f) {
    const std::vector<double> mass(p.size(), 1.0);
    auto engine = sim::make_scene_forces(kernel, sim::SceneLaw(law), 0.1, 1);
    engine->compute(box, p, mass, 0.01, false, f);
  };
  const auto spheres = [](std::vector<double> x) {
    Particles p;
    p.resize(x.size() / 3);
    p.position = std::move(x);
    p.radius.assign(p.size(), 0.5);
    p.velocity.assign(3 * p.size(), 0.0);
    p.omega.assign(3 * p.size(), 0.0);
    return p;
  };
  for (const std::string kernel : {"reference", "fast"}) {
    BOOST_TEST_CONTEXT(kernel) {
      ContactForces f;
      evaluate(kernel, spheres({}), f);  // N = 0
      BOOST_TEST(f.n_contacts == 0u);
      BOOST_TEST(f.virial.norm() == 0.0);
      evaluate(kernel, spheres({1, 2, 3}), f);  // N = 1: no contact with its own images (L > 2R)
      BOOST_TEST(f.n_contacts == 0u);
      BOOST_TEST(f.force.size() == 3u);
      BOOST_TEST(std::abs(f.force[0]) + std::abs(f.force[1]) + std::abs(f.force[2]) == 0.0);
      // delta = 0: centres exactly R_i + R_j = 1 apart touch but do not overlap: no contact.
      evaluate(kernel, spheres({2, 3, 3, 3, 3, 3}), f);
      BOOST_TEST(f.n_contacts == 0u);
      BOOST_TEST(f.force[0] == 0.0);
      // Just inside: one contact, the Hookean force k delta along the line of centres.
      evaluate(kernel, spheres({2, 3, 3, 2.999, 3, 3}), f);
      BOOST_TEST(f.n_contacts == 1u);
      BOOST_TEST(std::abs(f.force[0] + 1e-3) <= 1e-13);
      BOOST_TEST(std::abs(f.force[3] - 1e-3) <= 1e-13);
    }
  }
  // A NaN position reaches a kernel only from inside a run (the readers refuse it): the fast
  // kernel refuses it before its cell list, instead of an undefined cell index.
  ContactForces f;
  BOOST_CHECK_THROW(evaluate("fast", spheres({2, 3, 3, std::nan(""), 3, 3}), f), NumericalError);
  BOOST_CHECK_THROW(evaluate("fast", spheres({2, 3, 3, 1e300, 3, 3}), f), NumericalError);
}

// ---- Fuzzing's findings (RELIABILITY.md): every reproducer is now refused with exit status 2 ---

BOOST_AUTO_TEST_CASE(fuzzing_reproducers_are_refused_cleanly) {
  // tests/data/fuzz_regressions/<reader>-<name>: the harness's flag byte, then the file. Also
  // tests/data/hdf5_crashes/: files on which HDF5 1.10 itself crashes (SIGSEGV, SIGFPE) or loops;
  // the H5MD reader parses in a child process, so they too are input errors naming the file.
  TempDir tmp("jampack_hardening");
  int replayed = 0;
  for (const char* folder : {"tests/data/fuzz_regressions", "tests/data/hdf5_crashes"})
  for (const auto& e : fs::directory_iterator(fs::path(JAMPACK_SOURCE_DIR) / folder)) {
    const std::string name = e.path().filename().string();
    const std::string reader = name.substr(0, name.find('-'));
    const std::string bytes = read_bytes(e.path().string()).substr(1);
    const std::string extension = reader == "h5md" ? ".h5" : reader == "case" ? ".toml" : "." + reader;
    const std::string input = tmp / ("input" + extension);
    write_bytes(input, bytes);
    const CommandResult r =
        reader == "case" ? run_jampack(fmt::format("forces {} --case {} -o {}", packing, input, tmp / "f.csv"))
                         : run_jampack(fmt::format("convert {} {}", input, tmp / "out.xyz"));
    BOOST_TEST_MESSAGE(name << ": " << r.output);
    BOOST_TEST(r.signal == 0, name);
    BOOST_TEST(r.status == exit_input, name);
    BOOST_TEST(contains(r.output, input), name);
    ++replayed;
  }
  BOOST_TEST(replayed >= 20);
}

// The H5MD reader's child process (core/io/isolated_read.hpp): the child runs the whole read and
// only answers; what the caller gets is this process's own read, run only after the child's
// completed, on an unchanged file. A typed error of the child comes back as that type with its
// message, and this process does not read at all; a file that changed between the two reads is
// refused.
BOOST_AUTO_TEST_CASE(the_isolated_reader_reads_here_only_after_the_child_completed) {
  TempDir tmp("jampack_isolated_read");
  const std::string path = tmp / "file.h5";
  write_bytes(path, "bytes");
  const pid_t parent = ::getpid();
  int reads_here = 0;
  const auto from = [&](int child_step) {
    return [&, child_step] {
      Snapshot s;
      s.step = ::getpid() == parent ? (++reads_here, 7) : child_step;
      return s;
    };
  };
  BOOST_TEST(io::read_isolated(path, from(3), 10).step == 7);
  BOOST_TEST(reads_here == 1);

  reads_here = 0;
  const auto failing = [&]() -> Snapshot {
    if (::getpid() != parent) throw NumericalError("the child's message");
    ++reads_here;
    return {};
  };
  BOOST_CHECK_EXCEPTION(io::read_isolated(path, failing, 10), NumericalError,
                        [](const NumericalError& e) { return std::string(e.what()) == "the child's message"; });
  BOOST_TEST(reads_here == 0);

  const auto crashing = [&]() -> Snapshot {
    if (::getpid() != parent) {  // as HDF5 does on some damaged files (Boost.Test's handler off)
      ::signal(SIGSEGV, SIG_DFL);
      ::raise(SIGSEGV);
    }
    ++reads_here;
    return {};
  };
  BOOST_CHECK_EXCEPTION(io::read_isolated(path, crashing, 10), InputError, [&](const InputError& e) {
    return contains(e.what(), path) && contains(e.what(), "crashed reading it (signal 11");
  });
  BOOST_TEST(reads_here == 0);

  const auto changing = [&]() -> Snapshot {
    if (::getpid() != parent) write_bytes(path, "other bytes");  // as another writer would
    ++reads_here;
    return {};
  };
  BOOST_CHECK_EXCEPTION(io::read_isolated(path, changing, 10), InputError, [&](const InputError& e) {
    return contains(e.what(), path) && contains(e.what(), "changed while it was being read");
  });
  BOOST_TEST(reads_here == 0);
}

BOOST_AUTO_TEST_SUITE_END()
