// Values that used to crash a command, or pass silently, now get a clear error with the right exit
// status (README "Exit statuses"): each case below failed before the change that refuses it.
//   rdf      --rmax 1e-9 / 1e-2 / 1e-300: exit 70 (vector size), 4 (bad_alloc), a NaN table with
//            exit 0 -> a usage error (64) for r_max below 1e-6 of the box width, and 1e-2 works (the
//            cell grid is capped at ~2 cells per particle); r_max at half the
//            width: a message about r_max, not windows (2: the input's box)
//   coord    --W 8,8 (exit 4 for .h5, duplicate columns for .csv) -> 64; --phi 2 -> 64
//   fit, prepeak  --q-range -1:4 accepted -> 64
//   export   --skin 1000 on a 37-sigma box wrote `neighbor 1000 bin` -> 2; [output] snapshots are
//            named in the deck as not exported
//   report   a junk thermo.csv (exit 70) -> 2; a bad --baseline (exit 0, "none") -> 2; SIGINT
//            leaves no report.tmp-PID folder; an output that cannot be created -> 6
//   convert  a data file of one word (exit 0, 0 particles) -> 2
//   fit      a CRLF CSV: read as the same CSV
//   case     steps = 9223372036854775807: the message states the largest allowed value
//   nve      a packing periodic in z between walls at its box faces: the spheres pressed into the
//            walls named, not "blow-up ... reduce dt"
//   run      pressure so large that the barostat crushes the box: exit 3 (a blow-up), not 2
#define BOOST_TEST_MODULE bad_values
#include <boost/test/unit_test.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <string>

#include "tests/fixtures.hpp"

using namespace jampack::testing;

namespace {

const std::string packing = std::string(JAMPACK_SOURCE_DIR) + "/tests/data/jam_N1000_mus0.3.data";
const std::string small_case = std::string(JAMPACK_SOURCE_DIR) + "/cases/small/jam_mus0.3_N1000.toml";

void expect(const CommandResult& r, int status, const std::string& part) {
  BOOST_TEST(r.status == status, r.output);
  BOOST_TEST(contains(r.output, part), r.output);
}

}  // namespace

BOOST_AUTO_TEST_CASE(rdf_radii_are_bounded_before_anything_is_allocated) {
  TempDir tmp("jampack_bad_rdf");
  for (const char* r : {"1e-9", "1e-300"}) {
    BOOST_TEST_CONTEXT(r) {
      expect(run_jampack(fmt::format("rdf {} --rmax {} -o {}", packing, r, tmp / "g.csv")), 64,
             "expected at least 1e-6 of the box's smallest perpendicular width");
      BOOST_TEST(!fs::exists(tmp / "g.csv"));
    }
  }
  const auto big = run_jampack(fmt::format("rdf {} --rmax 100 -o {}", packing, tmp / "g.csv"));
  expect(big, 2, "reaches half the smallest perpendicular width");
  BOOST_TEST(!contains(big.output, "window"), big.output);
  // A short r_max (1e-2: 5e10 cells of r_max / 3 before the grid was capped at ~2 per particle,
  // bad_alloc) and one just above the floor work, gated (the fast histogram equals the reference):
  // no pair of the jammed packing is that close.
  for (const char* r : {"1e-2", "1e-4"}) {
    BOOST_TEST_CONTEXT(r) {
      const auto ok = run_jampack(fmt::format("rdf {} --rmax {} -o {}", packing, r, tmp / "g.csv"));
      BOOST_TEST(ok.status == 0, ok.output);
      BOOST_TEST(contains(read_bytes(tmp / "g.csv"), "gate: fast and reference histograms identical"));
    }
  }
}

BOOST_AUTO_TEST_CASE(coord_windows_and_phi_are_checked) {
  TempDir tmp("jampack_bad_coord");
  for (const char* out : {"c.h5", "c.csv"})
    expect(run_jampack(fmt::format("coord {} --W 8,8 -o {}", packing, tmp / out)), 64,
           "8 is given twice; expected each window diameter once");
  expect(run_jampack(fmt::format("coord {} --W 8 --phi 2 -o {}", packing, tmp / "c.csv")), 64,
         "a packing fraction is at most 1");
  BOOST_TEST(!fs::exists(tmp / "c.csv"));
}

BOOST_AUTO_TEST_CASE(q_ranges_start_at_zero_and_crlf_csv_is_read) {
  TempDir tmp("jampack_bad_q");
  const auto sq = run_jampack(fmt::format("sq {} --qmax 3 -o {}", packing, tmp / "sq.csv"));
  BOOST_REQUIRE_MESSAGE(sq.status == 0, sq.output);
  expect(run_jampack(fmt::format("fit {} --q-range -1:4 -o {}", tmp / "sq.csv", tmp / "f.json")), 64,
         "expected 0 <= QMIN < QMAX");
  expect(run_jampack(fmt::format("prepeak {} --baseline {} --q-range -1:4 -o {}", tmp / "sq.csv", tmp / "sq.csv",
                                 tmp / "p.json")),
         64, "expected 0 <= QMIN < QMAX");
  // The same table with CRLF line ends gives the same fit.
  std::string crlf;
  for (char c : read_bytes(tmp / "sq.csv")) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  write_bytes(tmp / "crlf.csv", crlf);
  const auto a = run_jampack(fmt::format("fit {} --q-range 1:3 -o {}", tmp / "sq.csv", tmp / "a.json"));
  const auto b = run_jampack(fmt::format("fit {} --q-range 1:3 -o {}", tmp / "crlf.csv", tmp / "b.json"));
  BOOST_REQUIRE_MESSAGE(a.status == 0 && b.status == 0, a.output << b.output);
  // The fitted numbers (the provenance keys name the input file, which differs).
  const auto fits = [](const std::string& json) {
    std::string out;
    for (const char* key : {"\"A\":", "\"A_err\":", "\"B\":", "\"B_err\":", "\"chi2_dof\":", "\"n_bins\":"}) {
      const std::size_t at = json.find(key);
      out += at == std::string::npos ? std::string("missing") : json.substr(at, json.find_first_of(",}", at) - at);
    }
    return out;
  };
  BOOST_TEST(fits(read_bytes(tmp / "a.json")) == fits(read_bytes(tmp / "b.json")));
}

BOOST_AUTO_TEST_CASE(export_checks_the_skin_and_names_what_it_does_not_export) {
  TempDir tmp("jampack_bad_export");
  for (const char* extra : {"", " --create-atoms"}) {
    BOOST_TEST_CONTEXT(extra) {
      expect(run_jampack(fmt::format("export lammps {} {} --skin 1000{}", small_case, tmp / "D", extra)), 2,
             "less than twice the neighbour-list cutoff 2 R_max + skin = 1001");
      BOOST_TEST(!fs::exists(tmp / "D/in.lammps"));
    }
  }
  const std::string timeline = std::string(JAMPACK_SOURCE_DIR) + "/cases/timeline/jam_mus0.3_timeline_N1e5.toml";
  const auto r = run_jampack(fmt::format("export lammps {} {} --create-atoms", timeline, tmp / "T"));
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  BOOST_TEST(contains(read_bytes(tmp / "T/in.lammps"), "# Not exported: [output] snapshots = [50000, 100000, 200000]"));
}

BOOST_AUTO_TEST_CASE(report_refuses_junk_inputs_and_cleans_up_after_a_signal) {
  TempDir tmp("jampack_bad_report");
  fs::create_directories(tmp / "run");
  fs::copy_file(packing, tmp / "run/final.data");
  write_bytes(tmp / "run/thermo.csv", "garbage\n");
  expect(run_jampack(fmt::format("report {} -o {}", tmp / "run", tmp / "R")), 2,
         "thermo.csv: line 1: expected the header of a jampack run's thermo.csv");
  fs::remove(tmp / "run/thermo.csv");
  write_bytes(tmp / "bad.csv", "x\n");
  expect(run_jampack(fmt::format("report {} -o {} --baseline {}", tmp / "run", tmp / "R", tmp / "bad.csv")), 2,
         "--baseline: " + (tmp / "bad.csv") + ": line 1: expected the header q_mean,S_mean,S_sem,n_vectors");
  BOOST_TEST(!fs::exists(tmp / "R"));
  expect(run_jampack(fmt::format("report {} -o /proc/jampack_report", tmp / "run")), 6, "/proc/jampack_report");
  // Ctrl-C during the steps: no working folder left behind, the report ends by the signal.
  const auto r = run_shell(fmt::format(
      "cd {} && {} report {} -o {} > out.txt 2>&1 & pid=$!; "
      "while ! ls -d {}.tmp-* > /dev/null 2>&1 && kill -0 $pid 2>/dev/null; do sleep 0.02; done; sleep 0.3; "
      "kill -INT $pid; wait $pid; echo \"status=$?\"",
      tmp.path.string(), JAMPACK_BINARY, tmp / "run", tmp / "S", tmp / "S"));
  BOOST_TEST(contains(r.output, "status=130"), r.output << read_bytes(tmp / "out.txt"));
  for (const auto& e : fs::directory_iterator(tmp.path))
    BOOST_TEST(!contains(e.path().filename().string(), "S.tmp-"), e.path());
}

BOOST_AUTO_TEST_CASE(convert_case_bounds_and_nve_walls_are_named) {
  TempDir tmp("jampack_bad_misc");
  write_bytes(tmp / "word.data", "hello\n");
  expect(run_jampack(fmt::format("convert {} {}", tmp / "word.data", tmp / "w.h5")), 2,
         "holds only a title line ('hello') and no header: not a LAMMPS data file");
  BOOST_TEST(!fs::exists(tmp / "w.h5"));

  std::string text = read_bytes(small_case);
  text.replace(text.find("max_steps = 2000000"), 19, "max_steps = 9223372036854775807");
  write_bytes(tmp / "big.toml", text);
  expect(run_jampack(fmt::format("run {} -o {}", tmp / "big.toml", tmp / "B")), 2,
         "max_steps = 9223372036854775807 is out of range; expected a number of steps >= 1, at most 2305843009213693951");

  // A packing made periodic in z, put between walls at its box faces: spheres pressed into the walls.
  write_bytes(tmp / "walls.toml", frictional_scene() + "[walls]\nzlo = 13.892237468451317\nzhi = 23.51878179972946\n");
  expect(run_jampack(fmt::format("nve {} --case {} --steps 10 -o {}", packing, tmp / "walls.toml", tmp / "n.h5")), 2,
         "of its radius: the state was not made between these walls");
  BOOST_TEST(!fs::exists(tmp / "n.h5"));
}

BOOST_AUTO_TEST_CASE(a_barostat_that_crushes_the_box_is_a_blow_up) {
  TempDir tmp("jampack_bad_crush");
  std::string text = read_bytes(small_case);
  text.replace(text.find("pressure = 1e-05"), 16, "pressure = 1000.0");
  write_bytes(tmp / "crush.toml", text);
  const auto r = run_jampack(fmt::format("run {} -o {} --threads 1 --no-check --max-overlap 1e9", tmp / "crush.toml",
                                         tmp / "C"));
  expect(r, 3, "the barostat crushed the box far past any packing of these spheres");
}
