// The pour stage of `jampack run` (sim/pour.hpp): deposition under gravity onto a flat floor.
//  * the case file's keys and the refusals of what cannot be poured (no floor, no gravity, a batch
//    that does not fit its layer, an empty box followed by another stage, walls beside a compress
//    stage, a box narrower than the list);
//  * one sphere falls as the closed form says (z = z0 - g t^2 / 2 to rounding: velocity Verlet is
//    exact for a constant force), touches the floor at the step sqrt(2 h / g) / dt gives, and
//    bounces to e^2 h (e of the damped Hookean floor contact);
//  * a small frictional bed at rest: the floor carries its weight (sum of the floor forces = N m g),
//    every sphere was inserted, the batches came one after the other as the rule says;
//  * the exported deck (fix pour batches) gives the same bed in LAMMPS to seed scatter;
//  * a pour continued from its checkpoint ends bit for bit where an uninterrupted one ends.
#define BOOST_TEST_MODULE pour
#include <boost/test/unit_test.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>

#include "core/errors.hpp"
#include "core/io/snapshot_io.hpp"
#include "core/protocol.hpp"
#include "sim/scene_forces.hpp"
#include "sim/dem_state.hpp"
#include "tests/fixtures.hpp"

using namespace jampack;
using namespace jampack::testing;

namespace {

// Frictionless or frictional spheres of unit mass and diameter on a frictionless floor at z = 0.
std::string pour_scene(double g, bool friction, double gamma_n = 0.3) {
  return fmt::format(R"([interaction]
kn = 1.0
damping = "mass_velocity"
gamma_n = {}
{}[particles]
diameter = 1.0
density = 1.909859317102744
[run]
dt = 0.03
seed = 3
[walls]
zlo = 0.0
tangential = "none"
[gravity]
acceleration = [0.0, 0.0, {}]
)",
                     gamma_n,
                     friction ? "tangential = \"linear_history\"\nkt = 0.2857142857142857\nxgamma_t = 0.5\nmu_s = 0.3\n" : "",
                     -g);
}

std::string pour_case(double g, bool friction, const std::string& box, const std::string& stage_keys,
                      int thermo_every = 1000, const std::string& output = "") {
  return pour_scene(g, friction) + "[initial]\nkind = \"empty\"\nbox_xy = " + box + "\n[[stage]]\nkind = \"pour\"\n" +
         stage_keys + fmt::format("[output]\nthermo_every = {}\n", thermo_every) + output;
}


bool abs_less(double a, double b) { return std::abs(a) < std::abs(b); }

}  // namespace

BOOST_AUTO_TEST_SUITE(pour_stage)

BOOST_AUTO_TEST_CASE(the_case_file_states_the_pour_and_refuses_what_cannot_be_poured) {
  TempDir tmp("jampack_pour_keys");
  write_bytes(tmp / "ok.toml", pour_case(1e-3, true, "[20.0, 20.0]",
                                         "n = 5000\nbatch = 500\ndrop_height = 10.0\nsettle_ke = 1e-12\nmax_steps = 100\n"));
  const Protocol p = read_protocol(tmp / "ok.toml");
  BOOST_TEST((p.initial.kind == InitialSpec::Kind::empty));
  BOOST_TEST(p.initial.box_xy[0] == 20.0);
  BOOST_REQUIRE_EQUAL(p.stages.size(), 1u);
  BOOST_TEST((p.stages[0].kind == StageKind::pour));
  BOOST_TEST(p.stages[0].pour_n == 5000);
  BOOST_TEST(p.stages[0].layer == 4.0);  // the default: 4 of the largest diameters
  BOOST_TEST(has_pour_stage(p));

  struct Bad {
    std::string text, message;
  };
  const std::string keys = "n = 100\nbatch = 50\ndrop_height = 5.0\nsettle_ke = 1e-12\nmax_steps = 100\n";
  const std::string no_floor = pour_case(1e-3, false, "[6.0, 6.0]", keys);
  const Bad bad[] = {
      {pour_case(1e-3, false, "[6.0, 6.0]", "n = 100\nbatch = 90\ndrop_height = 5.0\nsettle_ke = 1e-12\nmax_steps = 100\n"),
       "batch = 90: at most 82 spheres"},
      {pour_case(1e-3, false, "[6.0, 6.0]", "n = 10\nbatch = 20\ndrop_height = 5.0\nsettle_ke = 1e-12\nmax_steps = 100\n"),
       "batch = 20 is more than n = 10"},
      {pour_case(1e-3, false, "[6.0, 6.0]", "n = 10\nbatch = 5\ndrop_height = 0.0\nsettle_ke = 1e-12\nmax_steps = 100\n"),
       "drop_height = 0 is out of range"},
      {pour_case(1e-3, false, "[6.0, -1.0]", keys), "box_xy entry 2 is not a length > 0"},
      {pour_case(1e-3, false, "[6.0]", keys), "box_xy has 1 values"},
      {[&] {
         std::string t = no_floor;
         t.replace(t.find("zlo = 0.0"), 9, "zhi = 9.0");
         return t;
       }(),
       "a pour needs a floor (zlo) and no ceiling"},
      {pour_case(-1e-3, false, "[6.0, 6.0]", keys), "a pour needs gravity towards the floor"},
      {pour_case(1e-3, false, "[6.0, 6.0]", keys) + "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 10\n",
       "[stage 2 (relax)]: a case with a pour stage has pour stages only"},
      {pour_scene(1e-3, false) +
           "[initial]\nkind = \"random\"\nn = 100\nphi0 = 0.1\n[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 10\n",
       "walls and gravity belong to pour stages"},
  };
  for (const Bad& b : bad) {
    BOOST_TEST_CONTEXT(b.message) {
      write_bytes(tmp / "bad.toml", b.text);
      const std::string m = error_message<InputError>([&] { read_protocol(tmp / "bad.toml"); });
      BOOST_TEST(contains(m, b.message), m);
    }
  }
  // An empty box followed by another stage (no walls: the scene of a periodic packing).
  write_bytes(tmp / "empty.toml", frictional_scene() + "[initial]\nkind = \"empty\"\nbox_xy = [6.0, 6.0]\n"
                                  "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 10\n");
  BOOST_TEST(contains(error_message<InputError>([&] { read_protocol(tmp / "empty.toml"); }),
                      "[initial] kind = \"empty\" is followed by [stage 1 (relax)]"));
  // A box narrower than twice the list cutoff: refused by jampack run before anything is written.
  write_bytes(tmp / "narrow.toml", pour_case(1e-3, false, "[2.0, 2.0]",
                                             "n = 2\nbatch = 1\ndrop_height = 5.0\nsettle_ke = 1e-12\nmax_steps = 100\n"));
  const auto r = run_jampack("run " + (tmp / "narrow.toml") + " -o " + (tmp / "narrow") + " --threads 1");
  BOOST_TEST(r.status == 2, r.output);
  BOOST_TEST(contains(r.output, "[initial] box_xy: the box is 2 wide, less than twice the neighbour-list cutoff"), r.output);
}

// One frictionless sphere released at rest with its bottom h = 10 above the floor (layer = one
// diameter: its centre at z0 = h + R), g = 1e-3.
BOOST_AUTO_TEST_CASE(one_sphere_falls_as_the_closed_form_and_bounces_to_e_squared_h) {
  TempDir tmp("jampack_pour_one");
  const double g = 1e-3, h = 10.0, dt = 0.03, gamma = 0.3;
  write_bytes(tmp / "case.toml", pour_case(g, false, "[6.0, 6.0]",
                                           fmt::format("n = 1\nbatch = 1\ndrop_height = {}\nlayer = 1.0\n"
                                                       "settle_ke = 1e-30\nmax_steps = 20000\n", h), 1));
  const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --threads 1");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const Table t = read_csv(tmp / "out/thermo.csv");
  const auto step = column(t, "step"), ke = column(t, "ke_trans"), height = column(t, "bed_height"),
             inserted = column(t, "n_inserted");
  BOOST_TEST(inserted.front() == 1);
  // Free fall: KE = m (g t)^2 / 2 (m = 1) until the floor is touched at t_c = sqrt(2 h / g).
  const double t_c = std::sqrt(2 * h / g);
  const long touch = static_cast<long>(std::ceil(t_c / dt));
  for (long n = 1; n < touch - 1; n += 97)
    BOOST_TEST(ke[n] == 0.5 * (g * n * dt) * (g * n * dt), boost::test_tools::tolerance(1e-9));
  // The bed (a sphere touching the floor) appears at the step the closed form says, +- 1.
  long first_touch = -1;
  for (std::size_t n = 0; n < step.size(); ++n)
    if (height[n] > 0) {
      first_touch = static_cast<long>(step[n]);
      break;
    }
  BOOST_TEST(std::abs(first_touch - touch) <= 1, "first touch at step " << first_touch << ", closed form " << touch);
  // The rebound: the KE right after contact over the impact KE is e^2, e = exp(-beta pi / omega) of
  // m x'' = -k x - gamma m x' (beta = gamma / 2, omega = sqrt(k/m - beta^2)); then it rises to e^2 h.
  const double beta = gamma / 2, omega = std::sqrt(1 - beta * beta), e = std::exp(-beta * std::numbers::pi / omega);
  long after = -1;
  for (long n = first_touch; n < static_cast<long>(step.size()); ++n)
    if (height[n] == 0) {
      after = n;
      break;
    }
  BOOST_REQUIRE(after > 0);
  const double impact = 0.5 * 2 * g * h;  // m g h at the floor (m = 1)
  BOOST_TEST(ke[after] / impact == e * e, boost::test_tools::tolerance(0.03));
}

// The packing fraction of the slab lo <= z < hi of a bed (the exact sphere-slab volumes) over Lx Ly.
double slab_phi(const Snapshot& s, double lo, double hi, double area) {
  const auto below = [](double zc, double R, double z) {
    const double h = std::clamp(z - (zc - R), 0.0, 2 * R);
    return std::numbers::pi * h * h * (3 * R - h) / 3;
  };
  double v = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const double zc = s.particles.position[3 * i + 2], R = s.particles.radius[i];
    v += below(zc, R, hi) - below(zc, R, lo);
  }
  return v / (area * (hi - lo));
}

// 300 frictional spheres poured in batches of 60 into a 6 x 6 box, settled: the floor carries the
// weight of the bed and the batches entered one after the other.
BOOST_AUTO_TEST_CASE(a_settled_bed_rests_its_weight_on_the_floor) {
  TempDir tmp("jampack_pour_bed");
  const double g = 1e-3;
  write_bytes(tmp / "case.toml", pour_case(g, true, "[6.0, 6.0]",
                                           "n = 300\nbatch = 60\ndrop_height = 3.0\nsettle_ke = 1e-14\n"
                                           "max_steps = 400000\n", 500));
  const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --threads 2");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  BOOST_TEST(contains(read_bytes(tmp / "out/run.log"), "settled at step"));
  const Table t = read_csv(tmp / "out/thermo.csv");
  const auto inserted = column(t, "n_inserted"), bed = column(t, "bed_height");
  BOOST_TEST(inserted.front() == 60);
  BOOST_TEST(inserted.back() == 300);
  BOOST_TEST(std::is_sorted(inserted.begin(), inserted.end()));
  // ~300 spheres at phi ~ 0.6 over 36 sigma^2: a bed ~ 7 sigma high.
  BOOST_TEST(bed.back() > 5.0);
  BOOST_TEST(bed.back() < 10.0);
  const Snapshot s = io::read_snapshot(tmp / "out/final.h5");
  BOOST_REQUIRE_EQUAL(s.particles.size(), 300u);
  const Protocol p = read_protocol(tmp / "case.toml");
  // The forces of the bed as it rests, with its own springs (jampack forces --springs state).
  const sim::DemState rest = sim::dem_state_of(s, p.scene, tmp / "case.toml", "final.h5");
  const ContactForces out =
      sim::forces_of_state(rest, "reference", 0.1, 1, false, "final.h5", sim::Springs::of_state).forces;
  const std::vector<double>& mass = rest.mass;
  // At rest every sphere's pairs, floor and gravity balance; without the tangential springs
  // (LAMMPS's setup) the frictional part of the load is missing and they do not.
  const ContactForces zero = sim::forces_of_state(rest, "reference", 0.1, 1, false, "final.h5").forces;
  const double mg = mass.front() * g;
  const double residual = *std::max_element(out.force.begin(), out.force.end(), abs_less);
  const double residual_zero = *std::max_element(zero.force.begin(), zero.force.end(), abs_less);
  BOOST_TEST_MESSAGE(fmt::format("largest net force on a sphere / m g: {:.3g} with its springs, {:.3g} without",
                                 std::abs(residual) / mg, std::abs(residual_zero) / mg));
  BOOST_TEST(std::abs(residual) < 1e-3 * mg);
  BOOST_TEST(std::abs(residual_zero) > 0.05 * mg);
  double weight = 0;
  for (double m : mass) weight += m * g;
  BOOST_TEST_MESSAGE(fmt::format("floor force {:.10g}, weight {:.10g}", out.wall_force(2), weight));
  BOOST_TEST(out.wall_force(2) == weight, boost::test_tools::tolerance(1e-4));
  BOOST_TEST(std::abs(out.wall_force(0)) < 1e-9 * weight);  // a frictionless floor pushes along z only
  const double phi = slab_phi(s, 1.0, 5.0, 36.0);
  BOOST_TEST_MESSAGE(fmt::format("jampack bed: phi in 1 <= z < 5: {:.4f}", phi));
  BOOST_TEST(phi > 0.58);
  BOOST_TEST(phi < 0.66);
  // The exported deck in LAMMPS (fix pour batches, its own random numbers): the same bed to seed
  // scatter (the slab's phi within 0.02), every sphere in, settled by the same rule.
  if (std::system("command -v lmp > /dev/null 2>&1") != 0) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` is not installed; the LAMMPS pour did not run");
    return;
  }
  const auto e = run_jampack("export lammps " + (tmp / "case.toml") + " " + (tmp / "deck"));
  BOOST_REQUIRE_MESSAGE(e.status == 0, e.output);
  BOOST_TEST(!fs::exists(tmp / "deck/initial.data"));
  const auto l = run_shell("cd '" + (tmp / "deck") + "' && lmp -in in.lammps -log log.lammps -screen none");
  BOOST_REQUIRE_MESSAGE(l.status == 0, "lmp failed: " << l.output);
  BOOST_TEST(contains(read_bytes(tmp / "deck/log.lammps"), "Fix halt condition for fix-id jp_halt met"));
  const Snapshot lmp = io::read_snapshot(tmp / "deck/final.data");
  BOOST_REQUIRE_EQUAL(lmp.particles.size(), 300u);
  const double phi_lmp = slab_phi(lmp, 1.0, 5.0, 36.0);
  BOOST_TEST_MESSAGE(fmt::format("LAMMPS bed: phi in 1 <= z < 5: {:.4f}", phi_lmp));
  BOOST_TEST(std::abs(phi_lmp - phi) < 0.02);
}

// max_steps that ends the pour before its last batch ends the exported deck there too: both stop at
// that step with whole batches in, for either insertion rule (before the deck's end-of-stage jump,
// LAMMPS refused the next batch's `run ... upto` once its insertion runs had passed max_steps, and an
// insert_every run went past max_steps).
BOOST_AUTO_TEST_CASE(a_pour_cut_by_max_steps_ends_at_that_step_in_jampack_and_in_lammps) {
  const bool have_lmp = std::system("command -v lmp > /dev/null 2>&1") == 0;
  if (!have_lmp) BOOST_TEST_MESSAGE("SKIPPED: `lmp` is not installed; the capped LAMMPS pours did not run");
  // (batches fall clear of their layer in ~2800 steps: about three of the five are in at 7000)
  for (const std::string rule : {"", "insert_every = 2500\n"}) {
    BOOST_TEST_CONTEXT((rule.empty() ? "next batch when the last is clear" : "insert_every = 2500")) {
      TempDir tmp("jampack_pour_capped");
      write_bytes(tmp / "case.toml", pour_case(1e-3, true, "[6.0, 6.0]",
                                               "n = 300\nbatch = 60\ndrop_height = 3.0\nsettle_ke = 1e-14\n"
                                               "max_steps = 7000\n" + rule, 500));
      const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --no-check --threads 1");
      BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
      const Table t = read_csv(tmp / "out/thermo.csv");
      const auto step = column(t, "step"), inserted = column(t, "n_inserted");
      BOOST_TEST(step.back() == 7000);
      BOOST_TEST(inserted.back() >= 120);  // more than one batch in, not all five
      BOOST_TEST(inserted.back() < 300);
      if (!rule.empty()) BOOST_TEST(inserted.back() == 180);  // at steps 0, 2500 and 5000
      if (!have_lmp) continue;
      const auto e = run_jampack("export lammps " + (tmp / "case.toml") + " " + (tmp / "deck"));
      BOOST_REQUIRE_MESSAGE(e.status == 0, e.output);
      const auto l = run_shell("cd '" + (tmp / "deck") + "' && lmp -in in.lammps -log log.lammps -screen none");
      const std::string log = read_bytes(tmp / "deck/log.lammps");
      BOOST_REQUIRE_MESSAGE(l.status == 0 && !contains(log, "ERROR"),
                            "lmp failed: " << l.output << log.substr(log.size() > 2000 ? log.size() - 2000 : 0));
      const Snapshot lmp = io::read_snapshot(tmp / "deck/final.data");
      BOOST_TEST(lmp.step == 7000);
      BOOST_TEST(lmp.particles.size() % 60 == 0u);
      BOOST_TEST(lmp.particles.size() >= 120u);
      BOOST_TEST(lmp.particles.size() < 300u);
      if (!rule.empty()) BOOST_TEST(lmp.particles.size() == 180u);
    }
  }
}

// SIGTERM during a pour writes a checkpoint; --restart ends bit for bit where the whole run ends.
BOOST_AUTO_TEST_CASE(a_pour_continues_bit_for_bit_from_its_checkpoint) {
  TempDir tmp("jampack_pour_restart");
  write_bytes(tmp / "case.toml", pour_case(1e-3, true, "[6.0, 6.0]",
                                           "n = 180\nbatch = 60\ndrop_height = 3.0\nsettle_ke = 1e-30\n"
                                           "max_steps = 12000\n", 100, "checkpoint_every_steps = 1000\n"));
  const auto whole = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "whole") + " --no-check --threads 1");
  BOOST_REQUIRE_MESSAGE(whole.status == 0, whole.output);
  const auto cut = run_interrupted_after_row(tmp / "case.toml", tmp / "part", "1,5000,");
  BOOST_TEST_MESSAGE(cut.output);
  const auto rest = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "part") + " --restart " +
                                (tmp / "part/checkpoint.h5") + " --no-check --threads 2");
  BOOST_REQUIRE_MESSAGE(rest.status == 0, rest.output);
  const Snapshot a = io::read_snapshot(tmp / "whole/final.h5"), b = io::read_snapshot(tmp / "part/final.h5");
  BOOST_REQUIRE_EQUAL(a.particles.size(), 180u);
  BOOST_TEST((a.box == b.box));
  BOOST_TEST(a.particles.position == b.particles.position, boost::test_tools::per_element());
  BOOST_TEST(a.particles.velocity == b.particles.velocity, boost::test_tools::per_element());
}

// The shipped pours (cases/pour, written by tools/make_cases.py): the End Matter's four beds and a
// small variant of each, all loading, each holding what its name says.
BOOST_AUTO_TEST_CASE(every_shipped_pour_loads_and_holds_what_its_name_says) {
  const std::regex name_rule(R"(pour_mus([0-9.]+)_N([0-9e.]+)\.toml)");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(JAMPACK_SOURCE_DIR) / "cases/pour")) {
    const std::string file = entry.path().filename().string();
    std::smatch m;
    BOOST_TEST_CONTEXT(file) {
      BOOST_REQUIRE(std::regex_match(file, m, name_rule));
      const Protocol p = read_protocol(entry.path().string());
      BOOST_TEST(p.scene.interaction.mu_s == std::stod(m[1].str()));
      BOOST_TEST(p.scene.interaction.gamma_n == 0.3);
      BOOST_TEST(p.scene.gravity[2] == -1e-7);
      BOOST_TEST(p.scene.walls.lower);
      BOOST_TEST((p.scene.walls.law.tangential == Tangential::none));
      BOOST_REQUIRE_EQUAL(p.stages.size(), 1u);
      BOOST_TEST(static_cast<double>(p.stages[0].pour_n) == std::stod(m[2].str()));
      BOOST_TEST(p.stages[0].drop_height == 10.0);
      const std::int64_t n = p.stages[0].pour_n;
      BOOST_TEST(p.initial.box_xy[0] == (n == 2000000 ? 160.0 : n == 32000 ? 20.0 : 10.0));
      ++checked;
    }
  }
  BOOST_TEST(checked == 12);  // mu_s = 0, 0.03, 0.1, 0.3: full size, small and deep
}

BOOST_AUTO_TEST_SUITE_END()
