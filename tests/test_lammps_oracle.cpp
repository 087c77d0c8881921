// LAMMPS as an oracle for the reference contact law: the same configuration (data file written by
// jampack) run through the installed `lmp` with the equivalent `pair_style granular` line; the
// step-0 forces and torques (springs at zero, as in LAMMPS's setup) must agree to 1e-10 relative
// for every feature set. Skipped, with a message saying so, when `lmp` is not installed.
#define BOOST_TEST_MODULE lammps_oracle
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "compare/test_configurations.hpp"
#include "core/io/snapshot_io.hpp"
#include "fast/contacts.hpp"
#include "reference/contacts.hpp"
#include "sim/scene_forces.hpp"
#include "sim/verlet.hpp"
#include "tests/verlet_step.hpp"
#include "tests/fixtures.hpp"

using namespace jampack;
using jampack::testing::DumpFrame;
using jampack::testing::read_dump_frames;
namespace fs = std::filesystem;
namespace bdata = boost::unit_test::data;

namespace {

bool have_lmp() { return std::system("command -v lmp > /dev/null 2>&1") == 0; }

struct FeatureCase {
  const char* name;
  InteractionParams law;
  std::string pair_coeff;  // the LAMMPS equivalent
};

std::vector<FeatureCase> feature_cases() {
  std::vector<FeatureCase> c;
  InteractionParams base;
  base.kn = 1.0;
  base.gamma_n = 0.5;
  c.push_back({"normal only, mass_velocity", base, "hooke 1.0 0.5 tangential linear_nohistory 0 0 damping mass_velocity"});
  InteractionParams t = base;
  t.tangential = Tangential::linear_history;
  t.kt = 2.0 / 7.0;
  t.xgamma_t = 0.5;
  t.mu_s = 0.3;
  c.push_back({"+ sliding (linear_history)", t,
               "hooke 1.0 0.5 tangential linear_history 0.2857142857142857 0.5 0.3 damping mass_velocity"});
  InteractionParams r = t;
  r.rolling = Rolling::sds;
  r.k_roll = 2.0 / 7.0;
  r.gamma_roll = 0.125;
  r.mu_roll = 0.3;
  c.push_back({"+ rolling (sds)", r,
               "hooke 1.0 0.5 tangential linear_history 0.2857142857142857 0.5 0.3 rolling sds "
               "0.2857142857142857 0.125 0.3 damping mass_velocity"});
  InteractionParams w = r;
  w.twisting = Twisting::sds;
  w.k_twist = 0.0179;
  w.gamma_twist = 0.0078125;
  w.mu_twist = 0.075;
  c.push_back({"+ twisting (sds)", w,
               "hooke 1.0 0.5 tangential linear_history 0.2857142857142857 0.5 0.3 rolling sds "
               "0.2857142857142857 0.125 0.3 twisting sds 0.0179 0.0078125 0.075 damping "
               "mass_velocity"});
  InteractionParams m = t;
  m.damping = Damping::velocity;
  m.twisting = Twisting::marshall;
  c.push_back({"velocity damping, twisting marshall", m,
               "hooke 1.0 0.5 tangential linear_history 0.2857142857142857 0.5 0.3 twisting "
               "marshall damping velocity"});
  InteractionParams v = base;
  v.damping = Damping::viscoelastic;
  v.limit_damping = true;
  v.tangential = Tangential::linear_nohistory;
  v.xgamma_t = 0.5;
  v.mu_s = 0.3;
  c.push_back({"viscoelastic + limit_damping, linear_nohistory", v,
               "hooke 1.0 0.5 tangential linear_nohistory 0.5 0.3 damping viscoelastic "
               "limit_damping"});
  return c;
}

// A dense polydisperse configuration in a tilted periodic box, with random velocities and spins.
Snapshot dense_configuration() {
  const Box box = Box::from_lammps(0, 5, 0, 5.5, 0, 6, 1.2, -0.8, 1.1);
  Snapshot s = compare::random_configuration(160, box, 17);
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> rad(0.4, 0.6);
  std::normal_distribution<double> g(0, 0.05);
  const std::size_t n = s.particles.size();
  s.particles.radius.resize(n);
  s.particles.density.assign(n, 1.909859317102744);
  s.particles.velocity.resize(3 * n);
  s.particles.omega.resize(3 * n);
  for (auto& r : s.particles.radius) r = rad(rng);
  for (auto& v : s.particles.velocity) v = g(rng);
  for (auto& w : s.particles.omega) w = g(rng);
  return s;
}

// A bed between a floor (z = 0) and a ceiling (z = 6) in a box tilted in x-y, periodic in x and y
// only, with random velocities and spins: many spheres overlap a wall. Centres at least
// min_separation apart (in-plane minimum image), at least 0.24 from each wall.
Snapshot wall_configuration(double min_separation = 0) {
  Snapshot s = dense_configuration();
  s.box = Box::from_lammps(0, 5, 0, 5.5, 0, 6, 1.2, 0, 0);
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    Eigen::Vector3d x;
    for (bool ok = false; !ok;) {
      x = s.box.to_cartesian(Eigen::Vector3d(u(rng), u(rng), 0.04 + 0.92 * u(rng)));
      ok = true;
      for (std::size_t j = 0; j < i && ok; ++j) {
        const Eigen::Vector3d xj(s.particles.position[3 * j], s.particles.position[3 * j + 1],
                                 s.particles.position[3 * j + 2]);
        ok = s.box.minimum_image(x - xj, false).norm() >= min_separation;
      }
    }
    for (int c = 0; c < 3; ++c) s.particles.position[3 * i + c] = x(c);
  }
  s.periodic = {true, true, false};
  return s;
}

sim::SceneLaw wall_law(const InteractionParams& law, double g = 0.05) {
  sim::SceneLaw scene(law);
  scene.walls.lower = scene.walls.upper = true;
  scene.walls.z_lower = 0;
  scene.walls.z_upper = 6;
  scene.walls.law = law;
  scene.gravity = Eigen::Vector3d(0, 0, -g);
  return scene;
}

// The deck lines that add the same walls and gravity in LAMMPS.
std::string wall_deck(const std::string& coeff, double g = 0.05) {
  return "fix w all wall/gran granular " + coeff + " zplane 0.0 6.0\n" +
         fmt::format("fix g all gravity {} vector 0 0 -1\n", g);
}

// Forces and torques of the one frame of a `run 0` dump (id fx fy fz tqx tqy tqz).
DumpFrame read_force_dump(const std::string& path) {
  const std::vector<DumpFrame> frames = read_dump_frames(path);
  BOOST_REQUIRE_EQUAL(frames.size(), 1u);
  for (const auto& [id, row] : frames[0]) BOOST_REQUIRE_EQUAL(row.size(), 6u);
  return frames[0];
}

// Largest differences of positions, velocities and spins from a LAMMPS dump frame of
// `id xu yu zu vx vy vz omegax omegay omegaz`, the largest |v| and |w| there, and how far the
// particles moved from `start` (the same particles in the same order).
struct StateError {
  double dx = 0, dv = 0, dw = 0, vmax = 0, wmax = 0, moved = 0;
};
StateError state_error(const Particles& p, const DumpFrame& lmp, const Particles& start) {
  StateError e;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::vector<double>& l = lmp.at(p.id[i]);
    BOOST_REQUIRE_EQUAL(l.size(), 9u);
    for (int c = 0; c < 3; ++c) {
      e.dx = std::max(e.dx, std::abs(p.position[3 * i + c] - l[c]));
      e.dv = std::max(e.dv, std::abs(p.velocity[3 * i + c] - l[3 + c]));
      e.dw = std::max(e.dw, std::abs(p.omega[3 * i + c] - l[6 + c]));
      e.vmax = std::max(e.vmax, std::abs(l[3 + c]));
      e.wmax = std::max(e.wmax, std::abs(l[6 + c]));
      e.moved = std::max(e.moved, std::abs(p.position[3 * i + c] - start.position[3 * i + c]));
    }
  }
  return e;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lammps_oracle)

BOOST_DATA_TEST_CASE(step_zero_forces_and_torques_match_lammps_granular, bdata::xrange(6), k) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` (Debian package lammps) is not installed; the LAMMPS "
                       "oracle comparison did not run");
    return;
  }
  const FeatureCase fc = feature_cases()[k];
  const Snapshot s = dense_configuration();
  const fs::path dir = fs::temp_directory_path() / fmt::format("jampack_lmp_{}_{}", getpid(), k);
  fs::create_directories(dir);
  io::write_snapshot((dir / "config.data").string(), io::Format::lammps_data, s, Provenance{});
  {
    std::ofstream deck(dir / "in.oracle");
    deck << "units lj\natom_style sphere\nboundary p p p\nnewton off\ncomm_modify vel yes\n"
         << "read_data config.data\n"
         << "pair_style granular\npair_coeff * * " << fc.pair_coeff << "\n"
         << "neighbor 0.3 bin\ntimestep 0.001\nfix 1 all nve/sphere\n"
         << "dump d all custom 1 forces.dump id fx fy fz tqx tqy tqz\n"
         << "dump_modify d format float %.17g sort id\nrun 0\n";
  }
  const std::string cmd =
      fmt::format("cd '{}' && lmp -in in.oracle -log none -screen none > lmp.out 2>&1", dir.string());
  BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "lmp failed; see " << dir / "lmp.out");
  const auto lmp = read_force_dump((dir / "forces.dump").string());
  BOOST_REQUIRE(lmp.size() == s.particles.size());

  const std::vector<double> mass = sphere_masses(s.particles, 0.0);
  reference::HistoryMap history;
  const auto f = reference::contact_forces(s.box, s.particles, mass, fc.law, history, 0.001, false);
  BOOST_REQUIRE(f.n_contacts > 100u);
  double scale_f = 0, scale_t = 0, worst_f = 0, worst_t = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      scale_f = std::max(scale_f, std::abs(f.force[3 * i + c]));
      scale_t = std::max(scale_t, std::abs(f.torque[3 * i + c]));
    }
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const auto& l = lmp.at(s.particles.id[i]);
    for (int c = 0; c < 3; ++c) {
      worst_f = std::max(worst_f, std::abs(f.force[3 * i + c] - l[c]));
      worst_t = std::max(worst_t, std::abs(f.torque[3 * i + c] - l[3 + c]));
    }
  }
  BOOST_TEST_MESSAGE(fc.name << ": contacts " << f.n_contacts << ", max |dF|/max|F| = "
                             << worst_f / scale_f << ", max |dtau|/max|tau| = "
                             << (scale_t > 0 ? worst_t / scale_t : 0.0));
  BOOST_TEST(worst_f <= 1e-10 * scale_f);
  BOOST_TEST(worst_t <= 1e-10 * std::max(scale_t, 1e-300));
  // The fast kernel against LAMMPS directly (it is gated against the reference too).
  fast::ContactKernel kernel(fc.law, 0.1, 2);
  ContactForces g;
  kernel.compute(s.box, s.particles, mass, 0.001, false, g);
  BOOST_TEST(g.n_contacts == f.n_contacts);
  double worst_gf = 0, worst_gt = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const auto& l = lmp.at(s.particles.id[i]);
    for (int c = 0; c < 3; ++c) {
      worst_gf = std::max(worst_gf, std::abs(g.force[3 * i + c] - l[c]));
      worst_gt = std::max(worst_gt, std::abs(g.torque[3 * i + c] - l[3 + c]));
    }
  }
  BOOST_TEST(worst_gf <= 1e-10 * scale_f);
  BOOST_TEST(worst_gt <= 1e-10 * std::max(scale_t, 1e-300));
  fs::remove_all(dir);
}


// 1000 velocity-Verlet steps with every spring evolving (sliding, rolling, twisting history): the
// final positions, velocities and spins against LAMMPS nve/sphere. The two codes sum each
// particle's contact forces in different orders, so they differ by rounding (1e-16) from the first
// step; the dense, strongly overlapping start amplifies that over 1000 steps. The bound 1e-9 of the
// largest value is what a correct law with a different summation order meets (measured 2e-13);
// a wrong sign or factor in any term gives O(1e-3) or more.
// Feature sets 0, 1, 5 (normal; + sliding history; viscoelastic + linear_nohistory). Sets 2-4
// (rolling, twisting history) cannot match: LAMMPS 2021 (newton off) negates every history entry
// when a pair's copy passes to the other particle (a local-local pair becoming local-ghost as one
// particle crosses a periodic boundary). That is right for the sliding spring (antisymmetric under
// i <-> j) but flips the rolling spring and twist angle, which are symmetric (v_roll and Omega
// are). Shown with two rolling spheres: the torque on the crossing particle changes sign at the
// crossing in lmp, not in jampack (issue 3 note). jampack keeps the physical rule.
BOOST_DATA_TEST_CASE(thousand_step_trajectory_with_history_matches_lammps,
                     bdata::make({0, 1, 5}), k) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` is not installed; the LAMMPS trajectory comparison did not run");
    return;
  }
  const FeatureCase fc = feature_cases()[k];
  Snapshot s = dense_configuration();
  // Start from a gentler state: shrink radii so overlaps are moderate (contacts still ~1 per
  // particle and changing during the run).
  for (auto& r : s.particles.radius) r *= 0.8;
  const fs::path dir = fs::temp_directory_path() / fmt::format("jampack_lmp_traj_{}_{}", getpid(), k);
  fs::create_directories(dir);
  io::write_snapshot((dir / "config.data").string(), io::Format::lammps_data, s, Provenance{});
  const double dt = 0.005;
  const int steps = 1000;
  {
    std::ofstream deck(dir / "in.traj");
    deck << "units lj\natom_style sphere\nboundary p p p\nnewton off\ncomm_modify vel yes\n"
         << "read_data config.data\n"
         << "pair_style granular\npair_coeff * * " << fc.pair_coeff << "\n"
         << "neighbor 0.3 bin\nneigh_modify delay 0 every 1 check yes\n"
         << "timestep " << dt << "\nfix 1 all nve/sphere\n"
         << "dump d all custom " << steps << " final.dump id xu yu zu vx vy vz omegax omegay omegaz\n"
         << "dump_modify d format float %.17g sort id\nrun " << steps << "\n";
  }
  const std::string cmd =
      fmt::format("cd '{}' && lmp -in in.traj -log none -screen none > lmp.out 2>&1", dir.string());
  BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "lmp failed; see " << dir / "lmp.out");

  const std::vector<double> mass = sphere_masses(s.particles, 0.0);
  Particles p = s.particles;
  reference::HistoryMap history;
  auto forces = [&](Particles& q, bool update) {
    const auto f = reference::contact_forces(s.box, q, mass, fc.law, history, dt, update);
    q.force = f.force;
    q.torque = f.torque;
  };
  forces(p, false);  // LAMMPS setup: springs not advanced
  for (int k = 0; k < steps; ++k)
    sim::velocity_verlet_step(p, mass, dt, [&](Particles& q) { forces(q, true); });
  // The same run with the fast kernel (list rebuilds, slab-parity threads).
  Particles pf = s.particles;
  fast::ContactKernel kernel(fc.law, 0.1, 2);
  ContactForces ff;
  auto fast_forces = [&](Particles& q, bool update) {
    kernel.compute(s.box, q, mass, dt, update, ff);
    q.force = ff.force;
    q.torque = ff.torque;
  };
  fast_forces(pf, false);
  for (int k = 0; k < steps; ++k)
    sim::velocity_verlet_step(pf, mass, dt, [&](Particles& q) { fast_forces(q, true); });
  BOOST_TEST(kernel.builds() > 1);

  // Final state from the LAMMPS dump (its second frame): id, unwrapped x, v, omega.
  const std::vector<DumpFrame> frames = read_dump_frames((dir / "final.dump").string());
  BOOST_REQUIRE_EQUAL(frames.size(), 2u);
  const DumpFrame& lmp = frames[1];
  BOOST_REQUIRE(lmp.size() == p.size());
  const StateError ref = state_error(p, lmp, s.particles), fast = state_error(pf, lmp, s.particles);
  const double dx = ref.dx, dv = ref.dv, dw = ref.dw, vmax = ref.vmax, wmax = ref.wmax,
               moved = ref.moved, dx_fast = fast.dx, dv_fast = fast.dv, dw_fast = fast.dw;
  BOOST_TEST_MESSAGE(fc.name << ", 1000 steps: max |dx| = " << dx << " (largest displacement " << moved
                     << "), max |dv|/max|v| = " << dv / vmax << ", max |dw|/max|w| = " << dw / wmax
                     << ", contacts at the end " << history.size());
  BOOST_TEST(moved > 0.05);  // the configuration really evolved
  BOOST_TEST(dx <= 1e-9);
  BOOST_TEST(dv <= 1e-9 * vmax);
  BOOST_TEST(dw <= 1e-9 * wmax);
  BOOST_TEST_MESSAGE("  fast kernel: max |dx| = " << dx_fast << ", max |dv|/max|v| = " << dv_fast / vmax);
  BOOST_TEST(dx_fast <= 1e-9);
  BOOST_TEST(dv_fast <= 1e-9 * vmax);
  BOOST_TEST(dw_fast <= 1e-9 * wmax);
  fs::remove_all(dir);
}

// The reason rolling/twisting trajectories are not compared: two rolling spheres in contact, both
// inside the box, drift in +x until sphere 2 crosses the periodic boundary (step ~45 of 0.01).
// Before the crossing lmp and jampack agree to rounding; at the crossing lmp's torque on sphere 2
// changes sign (its rolling spring was negated when the pair's history passed to sphere 2), while
// jampack's continues smoothly. This test asserts that behaviour of the Debian lmp, so that a
// LAMMPS that fixes it is noticed (and the rolling trajectory comparison can then be enabled).
BOOST_AUTO_TEST_CASE(lammps_2021_negates_rolling_spring_when_a_pair_crosses_a_boundary) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` is not installed");
    return;
  }
  Snapshot s;
  s.box = Box::from_lammps(0, 10, 0, 10, 0, 10);
  s.particles.resize(2);
  s.particles.radius = {0.5, 0.5};
  s.particles.density.assign(2, 1.909859317102744);
  s.particles.position = {9.0, 5, 5, 9.95, 5, 5};
  s.particles.velocity = {0.1, 0.01, 0, 0.1, -0.01, 0};
  s.particles.omega = {0, 0, 0.05, 0.01, 0, -0.02};
  const fs::path dir = fs::temp_directory_path() / fmt::format("jampack_lmp_roll_{}", getpid());
  fs::create_directories(dir);
  io::write_snapshot((dir / "two.data").string(), io::Format::lammps_data, s, Provenance{});
  const int steps = 60;
  {
    std::ofstream deck(dir / "in.roll");
    deck << "units lj\natom_style sphere\nboundary p p p\nnewton off\ncomm_modify vel yes\n"
         << "read_data two.data\npair_style granular\n"
         << "pair_coeff * * hooke 1.0 0.0 tangential linear_nohistory 0 0 rolling sds 0.3 0.0 "
            "0.01 damping mass_velocity\n"
         << "neighbor 0.3 bin\nneigh_modify every 1 delay 0 check no\ntimestep 0.01\n"
         << "fix 1 all nve/sphere\ndump d all custom 1 t.dump id x tqz\n"
         << "dump_modify d format float %.17g sort id\nrun " << steps << "\n";
  }
  const std::string cmd =
      fmt::format("cd '{}' && lmp -in in.roll -log none -screen none > lmp.out 2>&1", dir.string());
  BOOST_REQUIRE(std::system(cmd.c_str()) == 0);
  // Torque z on sphere 2 per step from lmp.
  std::vector<double> lmp_tz, lmp_x2;
  for (const DumpFrame& frame : read_dump_frames((dir / "t.dump").string())) {
    const std::vector<double>& row = frame.at(2);  // id x tqz
    BOOST_REQUIRE_EQUAL(row.size(), 2u);
    lmp_x2.push_back(row[0]);
    lmp_tz.push_back(row[1]);
  }
  BOOST_REQUIRE(lmp_tz.size() == static_cast<std::size_t>(steps + 1));
  InteractionParams law;
  law.gamma_n = 0;
  law.tangential = Tangential::linear_nohistory;
  law.rolling = Rolling::sds;
  law.k_roll = 0.3;
  law.mu_roll = 0.01;
  const std::vector<double> mass{1.0, 1.0};
  Particles p = s.particles;
  reference::HistoryMap history;
  auto forces = [&](Particles& q, bool update) {
    const auto f = reference::contact_forces(s.box, q, mass, law, history, 0.01, update);
    q.force = f.force;
    q.torque = f.torque;
  };
  forces(p, false);
  int crossing = -1;
  double before = 0, jump = 0, ours_at_crossing = 0;
  for (int k = 1; k <= steps; ++k) {
    sim::velocity_verlet_step(p, mass, 0.01, [&](Particles& q) { forces(q, true); });
    const double d = std::abs(p.torque[5] - lmp_tz[k]);
    if (crossing < 0 && lmp_x2[k] < 5) crossing = k;  // wrapped to x ~ 0
    if (crossing < 0) before = std::max(before, d);
    else if (k == crossing) {
      jump = p.torque[5] + lmp_tz[k];  // sign flip: sum ~ 0
      ours_at_crossing = p.torque[5];
    }
  }
  BOOST_TEST_MESSAGE("crossing at step " << crossing << ": max |d tau_z| before " << before
                     << ", tau_z jampack + lmp at the crossing " << jump);
  BOOST_REQUIRE(crossing > 0);
  BOOST_TEST(before < 1e-15);  // identical law before the crossing
  // At the crossing lmp's torque is minus the rolling part of jampack's (the spring flipped; the
  // damping is zero here), so the sum is small compared with either.
  BOOST_TEST(std::abs(ours_at_crossing) > 1e-5);
  BOOST_TEST(std::abs(jump) < 0.25 * std::abs(ours_at_crossing));
  fs::remove_all(dir);
}

// Walls and gravity: LAMMPS fix wall/gran granular (the same coefficients as the pair) with
// zplane 0 6 and fix gravity, boundary p p f. Step-0 forces and torques of pairs + walls + gravity
// within 1e-10 of the largest, both kernels, every feature set.
BOOST_DATA_TEST_CASE(step_zero_forces_with_walls_and_gravity_match_lammps, bdata::xrange(6), k) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` is not installed; the LAMMPS wall comparison did not run");
    return;
  }
  const FeatureCase fc = feature_cases()[k];
  const Snapshot s = wall_configuration();
  const fs::path dir = fs::temp_directory_path() / fmt::format("jampack_lmp_wall_{}_{}", getpid(), k);
  fs::create_directories(dir);
  io::write_snapshot((dir / "config.data").string(), io::Format::lammps_data, s, Provenance{});
  {
    std::ofstream deck(dir / "in.oracle");
    deck << "units lj\natom_style sphere\nboundary p p f\nnewton off\ncomm_modify vel yes\n"
         << "read_data config.data\n"
         << "pair_style granular\npair_coeff * * " << fc.pair_coeff << "\n" << wall_deck(fc.pair_coeff)
         << "neighbor 0.3 bin\ntimestep 0.001\nfix 1 all nve/sphere\n"
         << "dump d all custom 1 forces.dump id fx fy fz tqx tqy tqz\n"
         << "dump_modify d format float %.17g sort id\nrun 0\n";
  }
  const std::string cmd =
      fmt::format("cd '{}' && lmp -in in.oracle -log none -screen none > lmp.out 2>&1", dir.string());
  BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "lmp failed; see " << dir / "lmp.out");
  const auto lmp = read_force_dump((dir / "forces.dump").string());
  BOOST_REQUIRE(lmp.size() == s.particles.size());
  const std::vector<double> mass = sphere_masses(s.particles, 0.0);
  for (const char* kernel : {"reference", "fast"}) {
    auto engine = sim::make_scene_forces(kernel, wall_law(fc.law), 0.1, 2);
    ContactForces f;
    engine->compute(s.box, s.particles, mass, 0.001, false, f);
    BOOST_REQUIRE(f.n_wall_contacts > 10u);
    double scale_f = 0, scale_t = 0, worst_f = 0, worst_t = 0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const auto& l = lmp.at(s.particles.id[i]);
      for (int c = 0; c < 3; ++c) {
        scale_f = std::max(scale_f, std::abs(f.force[3 * i + c]));
        scale_t = std::max(scale_t, std::abs(f.torque[3 * i + c]));
        worst_f = std::max(worst_f, std::abs(f.force[3 * i + c] - l[c]));
        worst_t = std::max(worst_t, std::abs(f.torque[3 * i + c] - l[3 + c]));
      }
    }
    BOOST_TEST_MESSAGE(fc.name << " (" << kernel << "): contacts " << f.n_contacts << ", wall contacts "
                               << f.n_wall_contacts << ", max |dF|/max|F| = " << worst_f / scale_f
                               << ", max |dtau|/max|tau| = " << (scale_t > 0 ? worst_t / scale_t : 0.0));
    BOOST_TEST(worst_f <= 1e-10 * scale_f);
    BOOST_TEST(worst_t <= 1e-10 * std::max(scale_t, 1e-300));
  }
  fs::remove_all(dir);
}

// 1000 steps between the walls under gravity: the final state against LAMMPS within 1e-9 (the
// argument of the periodic trajectory test above). pair_set and wall_set index feature_cases().
void wall_trajectory_matches_lammps(int pair_set, int wall_set) {
  const FeatureCase fc = feature_cases()[pair_set], wc = feature_cases()[wall_set];
  const int k = 10 * pair_set + wall_set;
  // Centres 0.6 apart: overlaps below 0.36 at the start (the all-overlapping step-0 bed would
  // launch spheres through the walls).
  Snapshot s = wall_configuration(0.6);
  for (auto& r : s.particles.radius) r *= 0.8;
  const fs::path dir = fs::temp_directory_path() / fmt::format("jampack_lmp_wtraj_{}_{}", getpid(), k);
  fs::create_directories(dir);
  io::write_snapshot((dir / "config.data").string(), io::Format::lammps_data, s, Provenance{});
  const double dt = 0.005;
  const int steps = 1000;
  const double g = 0.05;
  {
    std::ofstream deck(dir / "in.traj");
    deck << "units lj\natom_style sphere\nboundary p p f\nnewton off\ncomm_modify vel yes\n"
         << "read_data config.data\n"
         << "pair_style granular\npair_coeff * * " << fc.pair_coeff << "\n" << wall_deck(wc.pair_coeff, g)
         << "neighbor 0.3 bin\nneigh_modify delay 0 every 1 check yes\n"
         << "timestep " << dt << "\nfix 1 all nve/sphere\n"
         << "dump d all custom " << steps << " final.dump id xu yu zu vx vy vz omegax omegay omegaz\n"
         << "dump_modify d format float %.17g sort id\nrun " << steps << "\n";
  }
  const std::string cmd =
      fmt::format("cd '{}' && lmp -in in.traj -log none -screen none > lmp.out 2>&1", dir.string());
  BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "lmp failed; see " << dir / "lmp.out");
  const std::vector<DumpFrame> frames = read_dump_frames((dir / "final.dump").string());
  BOOST_REQUIRE_EQUAL(frames.size(), 2u);
  const DumpFrame& lmp = frames[1];
  BOOST_REQUIRE(lmp.size() == s.particles.size());
  const std::vector<double> mass = sphere_masses(s.particles, 0.0);
  for (const char* kernel : {"reference", "fast"}) {
    sim::SceneLaw scene = wall_law(fc.law, g);
    scene.walls.law = wc.law;
    auto engine = sim::make_scene_forces(kernel, scene, 0.1, 2);
    Particles p = s.particles;
    ContactForces f;
    bool update = false;
    auto forces = [&](Particles& q) {
      engine->compute(s.box, q, mass, dt, update, f);
      q.force = f.force;
      q.torque = f.torque;
    };
    forces(p);
    update = true;
    std::size_t most_on_walls = 0;
    for (int step = 0; step < steps; ++step) {
      sim::velocity_verlet_step(p, mass, dt, forces);
      most_on_walls = std::max(most_on_walls, f.n_wall_contacts);
    }
    const StateError e = state_error(p, lmp, s.particles);
    const double dx = e.dx, dv = e.dv, dw = e.dw, vmax = e.vmax, wmax = e.wmax, moved = e.moved;
    BOOST_TEST_MESSAGE(fc.name << ", walls " << wc.name << " (" << kernel << "), 1000 steps with walls and gravity: max |dx| = "
                       << dx << " (largest displacement " << moved << "), max |dv|/max|v| = " << dv / vmax
                       << ", max |dw|/max|w| = " << (wmax > 0 ? dw / wmax : 0.0)
                       << ", most wall contacts " << most_on_walls);
    BOOST_TEST(moved > 0.05);
    BOOST_TEST(most_on_walls > 5u);
    BOOST_TEST(dx <= 1e-9);
    BOOST_TEST(dv <= 1e-9 * vmax);
    BOOST_TEST(dw <= 1e-9 * std::max(wmax, 1e-300));
  }
  fs::remove_all(dir);
}

// Sets 0, 1, 5 on pairs and walls alike; and rolling + twisting (sds) springs on the walls, which
// LAMMPS keeps per particle (no boundary crossing negates them), under sliding pairs.
BOOST_DATA_TEST_CASE(thousand_steps_between_walls_under_gravity_match_lammps,
                     bdata::make({0, 1, 5, 13}), k) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` is not installed; the LAMMPS wall trajectory did not run");
    return;
  }
  if (k < 10) wall_trajectory_matches_lammps(k, k);
  else wall_trajectory_matches_lammps(k / 10, k % 10);
}

BOOST_AUTO_TEST_SUITE_END()
