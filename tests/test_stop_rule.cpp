// The compress stop rule's stress deviation over the components the barostat controls
// (sim/kinetic.hpp): tri ||sigma - P I||_F / P, aniso the normal stresses, iso the pressure.
//   * The three measures of one tensor, against their closed forms.
//   * A jammed packing sheared affinely (gamma = 1e-5, the size of its overlaps, so it stays
//     jammed: Z 3.93 -> 4.05) and held by nph aniso and nph iso: its shear stress (0.2 P at the
//     start), which a box that cannot shear cannot relax, keeps the full tensor's deviation at
//     ~0.04 P, above p_tol, when the packing is at rest (KE_trans/N < 1e-11); the stage stops by
//     the rule on the controlled components, and the exported deck halts at the same step in
//     lmp, in the same state
//     (box 1e-10 relative, positions 1e-9 diameters, as the barostat oracle of test_run).
//     (press/berendsen is the aniso rule's other user; LAMMPS refuses it on a triclinic box.)
#define BOOST_TEST_MODULE stop_rule
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <sstream>

#include "core/io/snapshot_io.hpp"
#include "core/protocol.hpp"
#include "sim/kinetic.hpp"
#include "tests/fixtures.hpp"
#include "tests/state_difference.hpp"

using namespace jampack;
using namespace jampack::testing;

BOOST_AUTO_TEST_CASE(deviation_measures_the_components_each_couple_controls) {
  const double P = 1e-5;
  Eigen::Matrix3d s;
  s << 1.10, 0.02, 0.00,  //
      0.02, 0.90, 0.01,   //
      0.00, 0.01, 1.03;
  s *= P;
  // tr/3 = 1.01 P; normal: 0.01 + 0.01 + 0.0009; shear: 2 (0.0004 + 0.0001)
  BOOST_TEST(sim::relative_stress_deviation(s, P, Couple::iso) == 0.01, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(sim::relative_stress_deviation(s, P, Couple::aniso) == std::sqrt(0.0209),
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(sim::relative_stress_deviation(s, P, Couple::tri) == std::sqrt(0.0219),
             boost::test_tools::tolerance(1e-12));
}

namespace {

bool have_lmp() { return std::system("command -v lmp > /dev/null 2>&1") == 0; }

}  // namespace

BOOST_AUTO_TEST_CASE(a_box_that_cannot_shear_stops_by_its_normal_stresses_in_both_engines) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` (Debian package lammps) is not installed");
    return;
  }
  // The LAMMPS-jammed packing (P = 1e-5, tri), sheared affinely by gamma in xy.
  TempDir tmp("jampack_stop_rule");
  Snapshot s = io::read_snapshot(JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data");
  const double gamma = 1e-5;  // of the order of the overlaps (P / k): it stays jammed
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = gamma;
  const double y0 = s.box.origin()(1);
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    s.particles.position[3 * i] += gamma * (s.particles.position[3 * i + 1] - y0);
  s.box = Box::from_matrix(s.box.origin(), shear * s.box.matrix());
  io::write_snapshot(tmp / "sheared.data", io::Format::lammps_data, s, Provenance{});

  const std::string P = "1e-5";
  for (const std::string barostat : {"barostat = \"nose_hoover\"\ncouple = \"aniso\"\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\n",
                                     "barostat = \"nose_hoover\"\ncouple = \"iso\"\npdamp = 12.0\nptemp = 0.01\n"
                                     "drag = 0.2\n"}) {
    BOOST_TEST_CONTEXT(barostat) {
      const Couple couple = barostat.find("aniso") != std::string::npos ? Couple::aniso : Couple::iso;
      write_bytes(tmp / "case.toml", frictional_scene() + "[initial]\nfile = \"sheared.data\"\n"
                                         "[[stage]]\nkind = \"compress\"\n" + barostat +
                                         "pressure = " + P + "\nke_tol = 1e-11\np_tol = 2e-2\n"
                                         "check_every = 100\nmax_steps = 20000\n[output]\nthermo_every = 100\n");
      fs::remove_all(tmp / "out");
      fs::remove_all(tmp / "deck");
      const auto j = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --no-check --threads 1");
      BOOST_REQUIRE_MESSAGE(j.status == 0, j.output);
      const std::string log = read_bytes(tmp / "out/run.log");
      const auto at = log.find("converged at step ");
      BOOST_REQUIRE_MESSAGE(at != std::string::npos, log);
      const long step = std::stol(log.substr(at + 18));
      BOOST_TEST(step < 20000);
      // The rule met on the controlled components; the full tensor's deviation (the tri rule)
      // stays above p_tol, held there by the shear stress.
      const std::vector<double> r = read_csv(tmp / "out/thermo.csv").rows.back();
      BOOST_REQUIRE_EQUAL(r.size(), 22u);
      BOOST_TEST(r[1] == step);
      Eigen::Matrix3d sigma;
      sigma << r[5], r[8], r[9], r[8], r[6], r[10], r[9], r[10], r[7];
      BOOST_TEST(sim::relative_stress_deviation(sigma, 1e-5, couple) < 2e-2);
      BOOST_TEST(sim::relative_stress_deviation(sigma, 1e-5, Couple::tri) > 2e-2);
      // The exported deck halts at the same step, in the same state.
      const Snapshot lmp = lammps_end_of(tmp / "case.toml", tmp / "deck");
      const Snapshot jp = io::read_snapshot(tmp / "out/final.data");
      BOOST_TEST(lmp.step == step);
      const StateDifference d = compare_states(lmp, jp);
      BOOST_TEST(d.box < 1e-10);
      BOOST_TEST(d.position < 1e-9);
    }
  }
}
