// g(r) (issue 19 §2, §6): fast and reference pair histograms identical (random centres in a cube
// and in the most tilted box, an FCC crystal with shells on bin edges); the ideal gas gives
// g = 1 within its statistical error in every bin; an FCC crystal has its shells at their
// distances with their multiplicities and nothing between; jampack rdf writes them and refuses an
// r_max beyond half the smallest width.
#define BOOST_TEST_MODULE rdf
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "compare/coord_compare.hpp"
#include "compare/test_configurations.hpp"
#include "core/io/snapshot_io.hpp"
#include "core/rdf.hpp"
#include "fast/rdf.hpp"
#include "reference/rdf.hpp"
#include "tests/fixtures.hpp"

using namespace jampack;
using namespace jampack::testing;

BOOST_AUTO_TEST_CASE(fast_and_reference_histograms_are_identical) {
  struct Case {
    const char* name;
    Snapshot s;
    double dr;
    std::size_t bins;
  };
  const Case cases[] = {
      {"random, cube", compare::random_configuration(3000, Box::from_lammps(0, 14, 0, 14, 0, 14), 21), 0.037, 180},
      {"random, tilts at +-1/2", compare::random_configuration(3000, Box::from_lammps(0, 14, 0, 13, 0, 15, 7, -7, 6.5), 22), 0.05, 100},
      {"fcc, shells on bin edges (dr = 1/20)", compare::fcc(7, 1.0), 0.05, 68},
      {"fcc in a re-tilted cell", compare::retilt(compare::fcc(7, 1.0), 1, -1, 1), 0.05, 28},
  };
  for (const Case& c : cases) {
    const PairHistogram ref = reference::pair_histogram(c.s.box, c.s.particles, c.dr, c.bins, 2);
    const PairHistogram fast = fast::pair_histogram(c.s.box, c.s.particles, c.dr, c.bins, 2);
    BOOST_TEST(ref.pairs == fast.pairs, c.name << boost::test_tools::per_element());
    std::uint64_t total = 0;
    for (auto k : ref.pairs) total += k;
    BOOST_TEST(total > 0u, c.name);
    BOOST_TEST(compare::check_pair_histogram(c.s.box, c.s.particles, c.dr, c.bins, 1000, 2) == 1000u);
  }
}

BOOST_AUTO_TEST_CASE(ideal_gas_gives_one_within_its_error) {
  const Box box = Box::from_lammps(0, 30, 0, 30, 0, 30, 4.0, 0.0, -3.0);
  const std::size_t n = 20000;
  const Snapshot s = compare::random_configuration(n, box, 33);
  const double dr = 0.1;
  const std::size_t bins = 140;  // r_max = 14
  const PairHistogram h = fast::pair_histogram(box, s.particles, dr, bins, 2);
  const std::vector<double> g = radial_distribution(h, n, box);
  std::size_t outside = 0;
  for (std::size_t k = 5; k < bins; ++k) {
    // P_k is binomial with mean M p_k: g's relative error is 1 / sqrt(M p_k) = 1 / sqrt(P_k).
    const double error = 1 / std::sqrt(static_cast<double>(h.pairs[k]));
    outside += std::fabs(g[k] - 1) > 4 * error;
    BOOST_TEST(std::fabs(g[k] - 1) < 5 * error, "bin " << k << ": g = " << g[k] << " +- " << error);
  }
  BOOST_TEST(outside <= 1u);
}

BOOST_AUTO_TEST_CASE(fcc_shells_sit_at_their_distances_with_their_multiplicities) {
  const Snapshot f = compare::fcc(8, 1.0);
  const double n = static_cast<double>(f.particles.size());
  const double dr = 0.013;
  const std::size_t bins = 160;  // r_max = 2.08
  const PairHistogram h = fast::pair_histogram(f.box, f.particles, dr, bins, 2);
  // |r|^2 = 1/2, 1, 3/2, 2, 5/2, 3, 7/2, 4 hold 12, 6, 24, 12, 24, 8, 48, 6 neighbours.
  const double r2[] = {0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4};
  const double z[] = {12, 6, 24, 12, 24, 8, 48, 6};
  std::vector<std::uint64_t> expected(bins, 0);
  for (int s = 0; s < 8; ++s) expected[static_cast<std::size_t>(std::sqrt(r2[s]) / dr)] += static_cast<std::uint64_t>(n * z[s] / 2);
  BOOST_TEST(h.pairs == expected, boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(rdf_command_writes_g_and_refuses_a_long_rmax) {
  TempDir tmp("jampack_rdf_cli");
  io::write_snapshot(tmp / "fcc.data", compare::fcc(6, 1.0), Provenance{});
  const auto r = run_jampack("rdf " + (tmp / "fcc.data") + " --rmax 1.3 --dr 0.1 -o " + (tmp / "g.csv") + " --threads 2");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string csv = read_bytes(tmp / "g.csv");
  BOOST_TEST(contains(csv, "gate: fast and reference histograms identical on 864 of the particles"), csv.substr(0, 600));
  BOOST_TEST(contains(csv, "\nr,g,pair_count\n"));
  // Bin [0.7, 0.8): the 12 nearest neighbours of each of the 864 sites, 864 * 12 / 2 pairs.
  BOOST_TEST(contains(csv, "\n0.75,"), csv);
  const std::string row = csv.substr(csv.find("\n0.75,") + 1);
  BOOST_TEST(row.substr(0, row.find('\n')).substr(row.rfind(',', row.find('\n')) + 1) == "5184");
  const auto e = run_jampack("rdf " + (tmp / "fcc.data") + " --rmax 3.5 -o " + (tmp / "bad.csv"));
  BOOST_TEST(e.status == 2);
  BOOST_TEST(contains(e.output, "reaches half the smallest perpendicular width"), e.output);
  BOOST_TEST(!fs::exists(tmp / "bad.csv"));
}

// g(r) of a LAMMPS-jammed packing (N = 4000, triclinic) against LAMMPS's own compute rdf on the
// same data file (pair_style zero for a 5-sigma neighbour list, 250 bins, run 0, printed with 17
// digits): the same bins hold pairs, and every g agrees to 1e-12 relative (the same pair counts
// under the same ideal-gas normalisation: measured 7e-14, the rounding of the two quotients).
BOOST_AUTO_TEST_CASE(g_of_r_matches_lammps_compute_rdf) {
  if (run_shell("command -v lmp").status != 0) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` is not installed; g(r) was not compared with LAMMPS");
    return;
  }
  TempDir tmp("jampack_rdf_lammps");
  const std::string packing = std::string(JAMPACK_SOURCE_DIR) + "/cases/packings/jam_N4000_mus0.3.data.gz";
  BOOST_REQUIRE(run_jampack("convert " + packing + " " + (tmp / "p.data")).status == 0);
  const auto ours = run_jampack("rdf " + (tmp / "p.data") + " --rmax 5 --dr 0.02 -o " + (tmp / "g.csv"));
  BOOST_REQUIRE_MESSAGE(ours.status == 0, ours.output);
  write_bytes(tmp / "in.rdf",
              "units lj\natom_style sphere\nboundary p p p\nread_data p.data\npair_style zero 5.0\n"
              "pair_coeff * *\nneighbor 0.0 bin\ncompute g all rdf 250\n"
              "fix g all ave/time 1 1 1 c_g[*] file rdf.txt mode vector format \" %.17g\"\nrun 0\n");
  const auto lmp = run_shell("cd '" + tmp.path.string() + "' && lmp -in in.rdf -log none -screen none");
  BOOST_REQUIRE_MESSAGE(lmp.status == 0, lmp.output);
  // rdf.txt: three comment lines, "step rows", then "bin r g coord" per row.
  std::istringstream theirs(read_bytes(tmp / "rdf.txt"));
  std::string line;
  for (int k = 0; k < 4; ++k) std::getline(theirs, line);
  std::istringstream table(read_bytes(tmp / "g.csv"));
  while (std::getline(table, line) && line != "r,g,pair_count") {}
  int bins = 0, filled = 0;
  double worst = 0;
  for (; std::getline(table, line); ++bins) {
    double r = 0, g = 0, count = 0, lr = 0, lg = 0, lcoord = 0;
    long bin = 0;
    BOOST_REQUIRE(std::sscanf(line.c_str(), "%lf,%lf,%lf", &r, &g, &count) == 3);
    BOOST_REQUIRE(theirs >> bin >> lr >> lg >> lcoord);
    BOOST_TEST(lr == r, boost::test_tools::tolerance(1e-12));
    BOOST_TEST((lg == 0) == (count == 0), "bin at r = " << r);
    if (count > 0) {
      worst = std::max(worst, std::abs(lg / g - 1));
      ++filled;
    }
  }
  BOOST_TEST(bins == 250);
  BOOST_TEST(filled > 150);  // contact at r ~ 1 up to r_max
  BOOST_TEST(worst <= 1e-12);
  BOOST_TEST_MESSAGE("g(r) against LAMMPS compute rdf: " << filled << " filled bins, largest relative difference " << worst);
}

// tools/plot_rdf.py draws the CSV (a 900 x 600 PNG at 150 dpi) and refuses another table.
BOOST_AUTO_TEST_CASE(plot_rdf_draws_the_table_and_refuses_another) {
  TempDir tmp("jampack_rdf_plot");
  io::write_snapshot(tmp / "fcc.data", compare::fcc(6, 1.0), Provenance{});
  BOOST_REQUIRE(run_jampack("rdf " + (tmp / "fcc.data") + " --rmax 2.5 -o " + (tmp / "g.csv")).status == 0);
  const std::string tool = JAMPACK_SOURCE_DIR "/tools/plot_rdf.py";
  std::string output;
  BOOST_REQUIRE_MESSAGE(run_command(fmt::format("'{}' '{}' '{}' -o '{}'", JAMPACK_PYTHON, tool, tmp / "g.csv", tmp / "g.png"),
                                    &output) == 0, output);
  BOOST_REQUIRE(run_command(fmt::format("'{}' -c \"import matplotlib.image as m; print(m.imread('{}').shape)\"",
                                        JAMPACK_PYTHON, tmp / "g.png"), &output) == 0);
  BOOST_TEST(contains(output, "(600, 900, 4)"), output);
  write_bytes(tmp / "sq.csv", "q_mean,S_mean,S_sem,n_vectors\n0.1,1,0.1,2\n0.2,1,0.1,2\n");
  BOOST_TEST(run_command(fmt::format("'{}' '{}' '{}' -o '{}'", JAMPACK_PYTHON, tool, tmp / "sq.csv", tmp / "x.png"),
                         &output) != 0);
  BOOST_TEST(contains(output, "expected the CSV of jampack rdf"), output);
}
