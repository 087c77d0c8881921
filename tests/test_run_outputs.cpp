// jampack run's files and lines (issue 18 §2, §4): the contract that scripts and users read.
//   * thermo.csv: `#` provenance lines, then the header exactly as documented; `stage` 1-based,
//     `step` within the stage (0 at its start), a row every thermo_every steps and one at the end
//     of every stage, `time` = (steps of the earlier stages + step) * dt from a random start.
//   * The last line on stdout, `jampack run: N=... stages=... steps=... phi=... Z=... P=...
//     wall=... s`, holds the last thermo row's values (to its printed digits).
//   * run.log: version, host, threads, kernel, the case file and its checksum, the gate's result
//     (or "skipped (--no-check)", or none needed for the reference kernel), why each stage
//     stopped, the final state and the wall time.
//   * final.data of a protocol with a tri stage declares a triclinic box; [initial] file = is
//     relative to the case file's folder, whatever the working directory.
//   * export lammps refuses a Berendsen stage on a triclinic box (LAMMPS would).
//   * Progress lines on stderr at a terminal, none otherwise.
//   * The neighbour list of a packing held under nph tri survives the moving box (run.log count).
//   * A failed gate (exit 5) writes run.log only, and leaves a continued run's files as they were.
#define BOOST_TEST_MODULE run_outputs
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <fmt/format.h>
#include <regex>
#include <sstream>
#include <vector>

#include "core/io/snapshot_io.hpp"
#include "tests/fixtures.hpp"

using namespace jampack;
using namespace jampack::testing;

namespace {

const char* kHeader =
    "stage,step,time,ke_trans,ke_rot,pxx,pyy,pzz,pxy,pxz,pyz,volume,phi,z_mean,z_nonrattler,"
    "rattler_fraction,lx,ly,lz,xy,xz,yz";

// relax 500 steps, then nph tri for 700 steps (tolerances no state meets), a row every 200.
std::string protocol(const std::string& initial) {
  return frictional_scene() + initial +
         "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 500\nzero_velocities = true\n"
         "[[stage]]\nkind = \"compress\"\nbarostat = \"nose_hoover\"\ncouple = \"tri\"\n"
         "pressure = 1e-5\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\nke_tol = 1e-30\np_tol = 1e-30\n"
         "max_steps = 700\n[output]\nthermo_every = 200\n";
}

// thermo.csv: read_csv, every row of the documented 22 columns.
Table read_thermo(const std::string& path) {
  Table t = read_csv(path);
  for (const auto& row : t.rows) BOOST_REQUIRE_EQUAL(row.size(), 22u);
  return t;
}

std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace

BOOST_AUTO_TEST_CASE(run_writes_the_documented_thermo_rows_final_line_and_log) {
  TempDir tmp("jampack_run_outputs");
  write_bytes(tmp / "case.toml", protocol("[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n"));
  const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "A") + " --threads 1");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);

  const Table t = read_thermo(tmp / "A/thermo.csv");
  BOOST_TEST(!t.comments.empty());
  BOOST_TEST(t.header == kHeader);
  // (stage, step) of every row, and time = (earlier stages' steps + step) * dt, dt = 0.03.
  const std::vector<std::pair<int, int>> expected = {{1, 0},   {1, 200}, {1, 400}, {1, 500}, {2, 0},
                                                     {2, 200}, {2, 400}, {2, 600}, {2, 700}};
  BOOST_REQUIRE_EQUAL(t.rows.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    BOOST_TEST_CONTEXT("row " << k) {
      BOOST_TEST(t.rows[k][0] == expected[k].first);
      BOOST_TEST(t.rows[k][1] == expected[k].second);
      const int offset = expected[k].first == 2 ? 500 : 0;
      BOOST_TEST(t.rows[k][2] == (offset + expected[k].second) * 0.03, boost::test_tools::tolerance(1e-12));
    }
  }
  BOOST_TEST(t.rows[4][3] == 0.0);  // zero_velocities at the end of the relax stage

  // stdout's last line: the final state, as the last row gives it.
  const std::vector<double>& last = t.rows.back();
  std::smatch m;
  const std::string line = last_line(r.output);
  BOOST_REQUIRE_MESSAGE(std::regex_match(line, m, std::regex(R"(jampack run: N=300 stages=2 steps=1200 phi=(\S+) )"
                                                             R"(Z=(\S+) P=(\S+) wall=(\S+) s)")),
                        line);
  BOOST_TEST(std::stod(m[1]) == last[12], boost::test_tools::tolerance(1e-5));
  BOOST_TEST(std::stod(m[2]) == last[13], boost::test_tools::tolerance(1e-4));
  BOOST_TEST(std::stod(m[3]) == (last[5] + last[6] + last[7]) / 3, boost::test_tools::tolerance(1e-5));
  BOOST_TEST(std::stod(m[4]) >= 0.0);

  const std::string log = read_bytes(tmp / "A/run.log");
  for (const char* part : {" run, host ", "1 threads, kernel fast", "command: ", "case file: ",
                           "initial state: random: n = 300, phi0 = 0.05, seed = 7",
                           "contact-kernel check (300 spheres of this scene", "): passed;",
                           "stage 1 (relax)", "steps done (500)", "stage 2 (compress)",
                           "max_steps reached (700 steps)", "final: N = 300, phi = ", "wall time "})
    BOOST_TEST(contains(log, part), "run.log lacks \"" << part << "\":\n" << log);

  // A tri stage: the data file declares the triclinic box.
  BOOST_TEST(contains(read_bytes(tmp / "A/final.data"), " xy xz yz"));
  BOOST_TEST(io::read_snapshot(tmp / "A/final.data").triclinic_box);
}

// [initial] file = "../A/final.data" in tmp/sub/case.toml, run from the root directory: the path is
// the case file's folder's. --no-check and the reference kernel are recorded in run.log.
BOOST_AUTO_TEST_CASE(relative_initial_file_and_the_gate_records) {
  TempDir tmp("jampack_run_outputs_relative");
  write_bytes(tmp / "start.toml", protocol("[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n"));
  const auto a = run_jampack("run " + (tmp / "start.toml") + " -o " + (tmp / "A") + " --threads 1 --no-check");
  BOOST_REQUIRE_MESSAGE(a.status == 0, a.output);
  BOOST_TEST(contains(read_bytes(tmp / "A/run.log"), "contact-kernel check skipped (--no-check)"));
  fs::create_directories(tmp / "sub");
  write_bytes(tmp / "sub/case.toml", protocol("[initial]\nfile = \"../A/final.data\"\n"));
  const auto b = run_shell(std::string("cd / && ") + JAMPACK_BINARY + " run " + (tmp / "sub/case.toml") +
                           " -o " + (tmp / "B") + " --kernel reference --threads 1");
  BOOST_REQUIRE_MESSAGE(b.status == 0, b.output);
  const std::string log = read_bytes(tmp / "B/run.log");
  BOOST_TEST(contains(log, "reference kernel: no check needed"), log);
  BOOST_TEST(contains(log, "sub/../A/final.data (frame -1)"), log);  // resolved by the case folder
  // It started where A ended: the first row's box is A's final box.
  const Snapshot start = io::read_snapshot(tmp / "A/final.data");
  const std::vector<double> first = read_thermo(tmp / "B/thermo.csv").rows.front();
  BOOST_TEST(first[16] == start.box.lx(), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(first[19] == start.box.xy(), boost::test_tools::tolerance(1e-9));
}

// LAMMPS's fix press/berendsen refuses a triclinic box: the export refuses a Berendsen stage on a
// tilted start (or beside a tri stage) naming the stage, before writing a deck lmp would reject.
BOOST_AUTO_TEST_CASE(export_refuses_berendsen_on_a_triclinic_box) {
  TempDir tmp("jampack_export_berendsen");
  const std::string berendsen =
      "[[stage]]\nkind = \"compress\"\nbarostat = \"berendsen\"\ncouple = \"aniso\"\npressure = 1e-5\n"
      "pdamp = 30.0\nmodulus = 1e-3\nke_tol = 1e-12\np_tol = 1e-3\nmax_steps = 100\n";
  write_bytes(tmp / "tilted.toml", frictional_scene() + "[initial]\nfile = \"" JAMPACK_SOURCE_DIR
                                       "/tests/data/jam_N1000_mus0.3.data\"\n" + berendsen);
  const auto r = run_jampack("export lammps " + (tmp / "tilted.toml") + " " + (tmp / "deck"));
  BOOST_TEST(r.status == 2);
  BOOST_TEST(contains(r.output, "[stage 1 (compress)] barostat = \"berendsen\""), r.output);
  BOOST_TEST(contains(r.output, "is tilted"), r.output);
  BOOST_TEST(!fs::exists(tmp / "deck/in.lammps"));
  // A tri stage beside it makes the box triclinic too (create_atoms writes a prism).
  write_bytes(tmp / "beside_tri.toml",
              frictional_scene() + "[initial]\nkind = \"random\"\nn = 50\nphi0 = 0.05\n" +
                  "[[stage]]\nkind = \"compress\"\nbarostat = \"nose_hoover\"\ncouple = \"tri\"\npressure = 1e-5\n"
                  "pdamp = 12.0\nptemp = 0.01\nke_tol = 1e-12\np_tol = 1e-3\nmax_steps = 100\n" + berendsen);
  const auto t = run_jampack("export lammps " + (tmp / "beside_tri.toml") + " " + (tmp / "deck3") + " --create-atoms");
  BOOST_TEST(t.status == 2);
  BOOST_TEST(contains(t.output, "[stage 2 (compress)] barostat = \"berendsen\""), t.output);
  BOOST_TEST(contains(t.output, "couple = \"tri\" makes the box triclinic"), t.output);
  // From a random (cubic) start it exports.
  write_bytes(tmp / "cubic.toml", frictional_scene() + "[initial]\nkind = \"random\"\nn = 50\nphi0 = 0.05\n" +
                                      "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 10\n" + berendsen);
  const auto c = run_jampack("export lammps " + (tmp / "cubic.toml") + " " + (tmp / "deck2"));
  BOOST_TEST(c.status == 0, c.output);
  BOOST_TEST(contains(read_bytes(tmp / "deck2/in.lammps"), "press/berendsen aniso"));
}

// Progress on stderr when it is a terminal (util-linux `script` gives the run a pseudo-terminal):
// the stage, step, phi, P/P_target, KE per particle, particle-steps/s and an ETA bound; none when
// stderr is a file or a pipe.
BOOST_AUTO_TEST_CASE(progress_is_shown_at_a_terminal_only) {
  if (std::system("command -v script > /dev/null 2>&1") != 0) {
    BOOST_TEST_MESSAGE("SKIPPED: `script` (util-linux) is not installed");
    return;
  }
  TempDir tmp("jampack_run_progress");
  write_bytes(tmp / "case.toml", protocol("[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n"));
  const std::string command = std::string(JAMPACK_BINARY) + " run " + (tmp / "case.toml") + " -o " + (tmp / "T") +
                              " --threads 1 --no-check";
  const auto t = run_shell("script -qec '" + command + "' /dev/null");
  if (t.status != 0 && (contains(t.output, "pseudo-terminal") || contains(t.output, "openpty"))) {
    BOOST_TEST_MESSAGE("SKIPPED: this machine gives `script` no pseudo-terminal: " << t.output);
    return;
  }
  BOOST_REQUIRE_MESSAGE(t.status == 0, t.output);
  for (const char* part : {"\r[stage 1 (relax)] step 400 phi 0.05", "stage ETA ", "\r[stage 2 (compress)] step 600 phi ",
                           ", P/P_target ", " particle-steps/s, at most ", " s more, KE/N "})
    BOOST_TEST(contains(t.output, part), "no \"" << part << "\" in:\n" << t.output);
  const auto p = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "P") + " --threads 1 --no-check");
  BOOST_REQUIRE_MESSAGE(p.status == 0, p.output);
  BOOST_TEST(!contains(p.output, "\r[stage"), p.output);
}

// The neighbour list survives a moving box (issue 18 §0): a jammed packing held by nph tri for
// 2000 steps, its box changing every step, builds its list once or twice (a list rebuilt at every
// change of the cell matrix would build 2000 times); run.log reports the count.
BOOST_AUTO_TEST_CASE(a_held_packing_keeps_its_list_while_the_box_moves) {
  TempDir tmp("jampack_run_list_builds");
  write_bytes(tmp / "case.toml",
              frictional_scene() + "[initial]\nfile = \"" JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data\"\n"
              "[[stage]]\nkind = \"compress\"\nbarostat = \"nose_hoover\"\ncouple = \"tri\"\npressure = 1e-5\n"
              "pdamp = 12.0\nptemp = 0.01\ndrag = 0.2\nke_tol = 1e-30\np_tol = 1e-30\nmax_steps = 2000\n"
              "[output]\nthermo_every = 1000\n");
  const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "H") + " --threads 1 --no-check");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string log = read_bytes(tmp / "H/run.log");
  std::smatch m;
  BOOST_REQUIRE_MESSAGE(std::regex_search(log, m, std::regex(R"(neighbour list: (\d+) builds in 2000 steps)")), log);
  const int builds = std::stoi(m[1]);
  BOOST_TEST(builds >= 1);
  BOOST_TEST(builds <= 2);
  const Table t = read_thermo(tmp / "H/thermo.csv");
  BOOST_TEST(t.rows.front()[11] != t.rows.back()[11]);  // the volume moved
  BOOST_TEST(t.rows.front()[19] != t.rows.back()[19]);  // and the tilt xy
}

// The gate's failure path. --check-trajectory-tolerance 0 is a criterion no two kernels that sum
// forces in different orders can meet (1000 steps of a dense flow amplify the rounding;
// compare/contacts_compare.hpp), so the run exits 5 naming the failed criterion, run.log records
// it, and nothing else is written. Continued from a checkpoint, a failed gate leaves thermo.csv
// as it was (even a row after the checkpoint, which a passing continuation cuts), the final files
// too, and run.log keeps the earlier run's lines. `jampack nve` refuses the same way.
BOOST_AUTO_TEST_CASE(a_failed_gate_exits_5_and_writes_only_run_log) {
  TempDir tmp("jampack_run_gate_fails");
  write_bytes(tmp / "case.toml", protocol("[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n"));
  const std::string run = "run " + (tmp / "case.toml") + " --threads 1 -o ";
  const std::string criterion = " > 0 after 1000 steps";  // position error X > 0 after 1000 steps

  const auto a = run_jampack(run + (tmp / "A") + " --check-trajectory-tolerance 0");
  BOOST_TEST(a.status == 5, a.output);
  BOOST_TEST(contains(a.output, "check failed"), a.output);
  BOOST_TEST(contains(a.output, criterion), a.output);
  const std::string log_a = read_bytes(tmp / "A/run.log");
  BOOST_TEST(contains(log_a, "contact-kernel check FAILED: the fast contact kernel disagrees with the "
                             "reference on a 300-particle sample of this scene: "), log_a);
  BOOST_TEST(contains(log_a, criterion), log_a);
  BOOST_TEST(contains(log_a, "---- case file ----"), log_a);
  BOOST_TEST(!contains(log_a, "): passed;"), log_a);
  for (const char* name : {"thermo.csv", "final.h5", "final.data", "checkpoint.h5", "snapshots.h5"})
    BOOST_TEST(!fs::exists(tmp / (std::string("A/") + name)), name << " written by a run whose gate failed");

  // A passing run records the tolerances it was held to (here tighter forces than the default);
  // stopped by SIGTERM once its first checkpoint exists, so that it can be continued.
  std::string long_case = protocol("[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n");
  long_case.replace(long_case.find("max_steps = 700"), 15, "max_steps = 2000000");
  long_case += "checkpoint_every_steps = 200\n";
  write_bytes(tmp / "long.toml", long_case);
  const auto b = run_shell(fmt::format(
      "{} run {} --threads 1 -o {} --check-force-tolerance 1e-13 > {} 2>&1 & pid=$!; "
      "while [ ! -f {} ] && kill -0 $pid 2>/dev/null; do sleep 0.02; done; kill -TERM $pid; wait $pid; "
      "echo \"status=$?\"",
      JAMPACK_BINARY, tmp / "long.toml", tmp / "B", tmp / "B.out", tmp / "B/checkpoint.h5"));
  BOOST_REQUIRE_MESSAGE(contains(b.output, "status=143"), b.output << read_bytes(tmp / "B.out"));
  const std::string log_b = read_bytes(tmp / "B/run.log");
  BOOST_TEST(contains(log_b, "(tolerances: force 1e-13, trajectory 1e-09)"), log_b);

  // A continuation whose gate fails: B's files as they were, a stray row included.
  const std::string last_row = last_line(read_bytes(tmp / "B/thermo.csv"));
  write_bytes(tmp / "B/thermo.csv", read_bytes(tmp / "B/thermo.csv") + "9" + last_row.substr(1) + "\n");
  std::vector<std::string> before;
  for (const char* name : {"thermo.csv", "checkpoint.h5"})
    before.push_back(read_bytes(tmp / (std::string("B/") + name)));
  const auto c = run_jampack("run " + (tmp / "long.toml") + " --threads 1 -o " + (tmp / "B") + " --restart " +
                             (tmp / "B/checkpoint.h5") + " --check-trajectory-tolerance 0");
  BOOST_TEST(c.status == 5, c.output);
  int k = 0;
  for (const char* name : {"thermo.csv", "checkpoint.h5"})
    BOOST_TEST(read_bytes(tmp / (std::string("B/") + name)) == before[k++], name << " changed by a continuation whose gate failed");
  const std::string log_c = read_bytes(tmp / "B/run.log");
  const std::string earlier = log_b.substr(0, log_b.find("---- case file ----"));
  BOOST_TEST(log_c.rfind(earlier, 0) == 0, "the earlier lines lost:\n" << log_c);
  BOOST_TEST(contains(log_c, "---- continued from"), log_c);
  BOOST_TEST(contains(log_c, "contact-kernel check FAILED: "), log_c);

  // jampack nve: exit 5, no output file.
  write_bytes(tmp / "scene.toml", frictional_scene());
  const auto d = run_jampack("nve " JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data --case " + (tmp / "scene.toml") +
                             " --steps 10 --threads 1 -o " + (tmp / "nve.h5") + " --check-trajectory-tolerance 0");
  BOOST_TEST(d.status == 5, d.output);
  BOOST_TEST(contains(d.output, criterion), d.output);
  BOOST_TEST(!fs::exists(tmp / "nve.h5"));
}
