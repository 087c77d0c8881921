// Stiff and extreme scenes of jampack run (issue 18 §7): each runs stably or is refused with a
// clear message, and what it gives is asserted.
//   * P = 1e-7: a packing jammed at 1e-5 is taken to 1e-7 (overlaps 100 times smaller) and held
//     there; from a dilute start the barostat's drive (P - sigma) V / W, W = (N+1) ptemp Pdamp^2,
//     compresses only if ptemp is lowered with P.
//   * mu_s = 1e6: runs, finite, and in the dilute phase compresses as mu_s = 0.3 does.
//   * dt at 0.9 of the velocity-Verlet limit 2/omega: a caged sphere oscillates faster than an
//     isolated pair, the run is stopped by the overlap check (exit 3) naming dt; beyond the limit
//     the case is refused before any work (exit 2).
//   * phi0 = 0.001 with N = 2e5 (a 471-sigma cube): the cell grids are sized by the particles, not
//     the volume (peak memory below 350 MB; a grid of the volume alone would be 8e7 cells).
#define BOOST_TEST_MODULE extreme
#include <boost/test/unit_test.hpp>

#include <sys/resource.h>

#include <cmath>

#include "tests/fixtures.hpp"

using namespace jampack::testing;

namespace {

std::string law(double mu_s, double dt = 0.03) { return frictional_scene(mu_s, dt); }

const std::string kDilute300 = "[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n"
                               "[[stage]]\nkind = \"relax\"\ngamma = 0.5\nsteps = 2000\nzero_velocities = true\n";

std::string nph_tri(double pressure, double ptemp, int max_steps, double p_tol = 1e-30) {
  return fmt::format("[[stage]]\nkind = \"compress\"\nbarostat = \"nose_hoover\"\ncouple = \"tri\"\n"
                     "pressure = {}\npdamp = 12.0\nptemp = {}\ndrag = 0.2\nke_tol = 1e-30\np_tol = {}\n"
                     "max_steps = {}\n",
                     pressure, ptemp, p_tol, max_steps);
}

// The rows of thermo.csv of stage `stage`: step, phi, P = tr(sigma)/3, KE_trans/N, z_mean.
struct Row {
  long step;
  double phi, P, ke, z;
};
std::vector<Row> thermo(const std::string& path, int stage) {
  std::vector<Row> rows;
  for (const std::vector<double>& v : read_csv(path).rows) {
    BOOST_REQUIRE_EQUAL(v.size(), 22u);
    for (double x : v) BOOST_REQUIRE(std::isfinite(x));
    if (static_cast<int>(v[0]) == stage)
      rows.push_back({static_cast<long>(v[1]), v[12], (v[5] + v[6] + v[7]) / 3, v[3], v[13]});
  }
  return rows;
}

// Runs a case; returns the compress stage's rows.
std::vector<Row> run_case(TempDir& tmp, const std::string& name, const std::string& text, int stage) {
  write_bytes(tmp / (name + ".toml"), text + "[output]\nthermo_every = 5000\n");
  const auto r = run_jampack("run " + (tmp / (name + ".toml")) + " -o " + (tmp / name) + " --no-check --threads 2");
  BOOST_REQUIRE_MESSAGE(r.status == 0, name << ": " << r.output);
  return thermo(tmp / (name + "/thermo.csv"), stage);
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_jammed_packing_is_taken_to_p_1e_7_and_held_there) {
  TempDir tmp("jampack_extreme_hold");
  const auto rows = run_case(tmp, "hold",
                             law(0.3) + "[initial]\nfile = \"" JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data\"\n" +
                                 nph_tri(1e-7, 1e-4, 40000),
                             1);
  BOOST_REQUIRE_EQUAL(rows.size(), 9u);
  BOOST_TEST(rows.front().P == 1e-5, boost::test_tools::tolerance(0.01));  // jammed at 1e-5
  for (const Row& r : rows) {
    if (r.step < 10000) continue;
    BOOST_TEST(r.P == 1e-7, boost::test_tools::tolerance(0.02));  // held within 2 %
    BOOST_TEST(std::fabs(r.phi - rows.front().phi) < 1e-3);          // overlaps shrink, phi barely moves
  }
  BOOST_TEST(rows.back().ke < 2e-12);  // coming to rest
  BOOST_TEST(rows.back().z > 3.0);     // re-jammed (it was 4.08 at 1e-5)
}

BOOST_AUTO_TEST_CASE(a_dilute_start_at_p_1e_7_compresses_only_with_ptemp_lowered_with_p) {
  TempDir tmp("jampack_extreme_low_p");
  const auto reference = run_case(tmp, "p5", law(0.3) + kDilute300 + nph_tri(1e-5, 1e-2, 20000), 2);
  const auto scaled = run_case(tmp, "p7_scaled", law(0.3) + kDilute300 + nph_tri(1e-7, 1e-4, 20000), 2);
  const auto unscaled = run_case(tmp, "p7", law(0.3) + kDilute300 + nph_tri(1e-7, 1e-2, 20000), 2);
  BOOST_TEST_MESSAGE(fmt::format("phi after 20000 steps: P 1e-5 ptemp 1e-2 {:.4f}, P 1e-7 ptemp 1e-4 {:.4f}, "
                                 "P 1e-7 ptemp 1e-2 {:.4f}",
                                 reference.back().phi, scaled.back().phi, unscaled.back().phi));
  BOOST_TEST(reference.back().phi > 0.2);
  BOOST_TEST(scaled.back().phi > 0.12);   // compressing (0.149 measured)
  BOOST_TEST(unscaled.back().phi < 0.055);  // 100 times weaker drive: 0.0519 measured
  for (const auto* rows : {&reference, &scaled, &unscaled})
    for (std::size_t k = 1; k < rows->size(); ++k) BOOST_TEST((*rows)[k].phi > (*rows)[k - 1].phi);
}

BOOST_AUTO_TEST_CASE(huge_sliding_friction_runs_and_compresses_as_moderate_friction) {
  TempDir tmp("jampack_extreme_mu");
  const auto huge = run_case(tmp, "mu1e6", law(1e6) + kDilute300 + nph_tri(1e-5, 1e-2, 20000), 2);
  const auto moderate = run_case(tmp, "mu0.3", law(0.3) + kDilute300 + nph_tri(1e-5, 1e-2, 20000), 2);
  BOOST_TEST_MESSAGE(fmt::format("phi after 20000 steps: mu_s 1e6 {:.4f}, 0.3 {:.4f}", huge.back().phi,
                                 moderate.back().phi));
  // Few contacts in the dilute phase: friction barely matters (0.2439 against 0.2440 measured).
  BOOST_TEST(std::fabs(huge.back().phi - moderate.back().phi) < 0.005);
  BOOST_TEST(huge.back().phi > 0.2);
}

BOOST_AUTO_TEST_CASE(time_step_near_the_limit_is_stopped_and_beyond_it_refused) {
  TempDir tmp("jampack_extreme_dt");
  // 0.9 of the tangential mode's limit 2/omega = 1.41421 (the tightest of this law).
  write_bytes(tmp / "near.toml", law(0.3, 1.2727) + kDilute300 + nph_tri(1e-5, 1e-2, 40000) +
                                     "[output]\nthermo_every = 5000\n");
  const auto near = run_jampack("run " + (tmp / "near.toml") + " -o " + (tmp / "near") + " --no-check --threads 2");
  BOOST_TEST(near.status == 3, near.output);
  BOOST_TEST(contains(near.output, "blow-up at step"), near.output);
  BOOST_TEST(contains(near.output, "reduce dt (now 1.2727)"), near.output);
  BOOST_TEST(!fs::exists(tmp / "near/final.data"));  // nothing presented as a result
  write_bytes(tmp / "beyond.toml", law(0.3, 1.5) + kDilute300 + nph_tri(1e-5, 1e-2, 40000));
  const auto beyond = run_jampack("run " + (tmp / "beyond.toml") + " -o " + (tmp / "beyond") + " --no-check");
  BOOST_TEST(beyond.status == 2, beyond.output);
  BOOST_TEST(contains(beyond.output, "exceeds the velocity-Verlet stability limit 1.41421"), beyond.output);
  BOOST_TEST(!fs::exists(tmp / "beyond/thermo.csv"));
}

BOOST_AUTO_TEST_CASE(a_very_dilute_start_is_sized_by_its_particles_not_its_volume) {
  TempDir tmp("jampack_extreme_dilute");
  const auto rows = run_case(tmp, "dilute",
                             law(0.3) + "[initial]\nkind = \"random\"\nn = 200000\nphi0 = 0.001\n"
                                        "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 20\n",
                             1);
  BOOST_TEST(rows.back().phi == 0.001, boost::test_tools::tolerance(1e-10));  // sums of 2e5 volumes
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);  // the largest child so far: this run (kB)
  BOOST_TEST_MESSAGE("peak resident memory of the largest run: " << usage.ru_maxrss / 1024 << " MB");
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's shadow memory and redzones about double the resident size (676 MB measured):
  // there the bound is three times the Release build's.
  BOOST_TEST(usage.ru_maxrss < 3 * 350 * 1024);
#else
  BOOST_TEST(usage.ru_maxrss < 350 * 1024);
#endif
}
