// jampack run / jampack export lammps (issue 18): the protocol stages against LAMMPS and against
// the physics they must obey.
//   * LAMMPS oracle: the exported deck of a protocol (relax + compress: nph/sphere tri, aniso
//     with a barostat chain, tri with a chain sub-cycled (ploop 3), iso without MTK terms,
//     press/berendsen iso and aniso, and tri on a jammed
//     packing) run by the Debian `lmp` from the same initial data ends in the same box and
//     positions as `jampack run`. Bound: box matrix 1e-10 relative, positions 1e-9 diameters
//     (measured: <= 7e-14 and <= 8e-12 after 1000 + 3000 steps; the rest is rounding that a
//     chaotic packing amplifies, so the bound leaves room for another compiler's rounding).
//   * The MTK conserved quantity KE + PE + P (V - V0) + sum 1/2 W eps_dot^2 of a frictionless,
//     undamped scene under nph (drag 0, no chain) stays constant.
//   * A barostat holds P on a jammed packing; relax removes the overlaps of a random start at
//     phi0 = 0.3 without blowing up; 1 and 2 threads give the same bits; bad case files are
//     refused naming the stage and key.
#define BOOST_TEST_MODULE run
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <numbers>
#include <sstream>

#include "compare/contacts_compare.hpp"
#include "compare/test_configurations.hpp"
#include "core/errors.hpp"
#include "core/io/lammps_deck.hpp"
#include "core/io/snapshot_io.hpp"
#include "core/protocol.hpp"
#include "sim/kinetic.hpp"
#include "sim/nose_hoover.hpp"
#include "sim/parallel_pass.hpp"
#include "sim/random_start.hpp"
#include "sim/stages.hpp"
#include "sim/verlet.hpp"
#include "tests/fixtures.hpp"
#include "tests/state_difference.hpp"

using namespace jampack;
using namespace jampack::testing;

namespace {

bool have_lmp() { return std::system("command -v lmp > /dev/null 2>&1") == 0; }

const std::string kFrictional = frictional_scene();

const char* kRelax = R"([[stage]]
kind = "relax"
gamma = 1.0
steps = 1000
zero_velocities = true
)";

std::string compress(const std::string& barostat_lines, int max_steps = 3000) {
  return "[[stage]]\nkind = \"compress\"\n" + barostat_lines +
         fmt::format("pressure = 1e-5\nke_tol = 1e-30\np_tol = 1e-30\nmax_steps = {}\n", max_steps);
}

const std::string kRandom300 = "[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n";

// Non-comment lines of a text file.
std::string data_lines(const std::string& path) {
  std::istringstream in(read_bytes(path));
  std::string line, out;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line.rfind("LAMMPS data file", 0) != 0) out += line + "\n";
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(exported_deck_in_lammps_ends_where_jampack_run_ends) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` (Debian package lammps) is not installed; the LAMMPS oracle of "
                       "the barostats did not run");
    return;
  }
  struct Variant {
    const char* name;
    std::string initial, stages;
    double volume_change;  // at least this relative change: the box really moved
  };
  const std::string jammed = "[initial]\nfile = \"" JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data\"\n";
  const std::vector<Variant> variants = {
      {"nph tri, drag 0.2", kRandom300,
       kRelax + compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\n"), 0.2},
      {"nph aniso, pchain 3", kRandom300,
       kRelax + compress("barostat = \"nose_hoover\"\ncouple = \"aniso\"\npdamp = 12.0\nptemp = 0.01\n"
                         "drag = 0.2\npchain = 3\n"), 0.5},
      {"nph iso, mtk no, no drag", kRandom300,
       kRelax + compress("barostat = \"nose_hoover\"\ncouple = \"iso\"\npdamp = 12.0\nptemp = 0.01\nmtk = false\n"), 0.5},
      // fix_nh divides the barostat drag by ploop, the number of sub-cycles of the chain, not
      // by pchain (dem-model.md §3): a chain sub-cycled three times with a strong drag.
      {"nph tri, pchain 2, ploop 3, drag 0.5", kRandom300,
       kRelax + compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\nptemp = 0.01\n"
                         "drag = 0.5\npchain = 2\nploop = 3\n"), 0.2},
      {"press/berendsen iso", kRandom300,
       kRelax + compress("barostat = \"berendsen\"\ncouple = \"iso\"\npdamp = 30.0\nmodulus = 1e-3\n"), 0.02},
      {"press/berendsen aniso", kRandom300,
       kRelax + compress("barostat = \"berendsen\"\ncouple = \"aniso\"\npdamp = 30.0\nmodulus = 1e-3\n"), 0.02},
      {"nph tri on a jammed packing", jammed,
       compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\n", 2000), 5e-6},
  };
  for (const Variant& v : variants) {
    BOOST_TEST_CONTEXT(v.name) {
      TempDir tmp("jampack_run_oracle");
      write_bytes(tmp / "case.toml", std::string(kFrictional) + v.initial + v.stages +
                                         "[output]\nthermo_every = 1000\n");
      const auto e = run_jampack("export lammps " + (tmp / "case.toml") + " " + (tmp / "deck"));
      BOOST_REQUIRE_MESSAGE(e.status == 0, e.output);
      const auto l = run_shell("cd '" + (tmp / "deck") + "' && lmp -in in.lammps -log log.lammps -screen none");
      BOOST_REQUIRE_MESSAGE(l.status == 0, "lmp failed: " << l.output << read_bytes(tmp / "deck/log.lammps"));
      const auto j = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --no-check --threads 2");
      BOOST_REQUIRE_MESSAGE(j.status == 0, j.output);
      const Snapshot lmp = io::read_snapshot(tmp / "deck/final.data");
      const Snapshot jp = io::read_snapshot(tmp / "out/final.data");
      const StateDifference d = compare_states(lmp, jp);
      BOOST_TEST_MESSAGE(fmt::format("{}: box {:.2e} relative, positions {:.2e}, volume lmp {:.10g} jampack {:.10g}",
                                     v.name, d.box, d.position, lmp.box.volume(), jp.box.volume()));
      BOOST_TEST(d.box < 1e-10);
      BOOST_TEST(d.position < 1e-9);
      // The box really moved (the comparison is not of two untouched boxes).
      const Snapshot start = io::read_snapshot(tmp / "deck/initial.data");
      BOOST_TEST(std::fabs(start.box.volume() - lmp.box.volume()) > v.volume_change * start.box.volume());
      // The deck on 2 MPI ranks (the first variant): the same end to rounding.
      if (&v == &variants.front() && std::system("command -v mpirun > /dev/null 2>&1") == 0) {
        const auto m = run_shell("cd '" + (tmp / "deck") + "' && mpirun --allow-run-as-root --oversubscribe -np 2 "
                                 "lmp -in in.lammps -log log2.lammps -screen none");
        BOOST_REQUIRE_MESSAGE(m.status == 0, "mpirun -np 2 lmp failed: " << m.output);
        const StateDifference d2 = compare_states(io::read_snapshot(tmp / "deck/final.data"), jp);
        BOOST_TEST_MESSAGE(fmt::format("{}, 2 ranks: box {:.2e}, positions {:.2e}", v.name, d2.box, d2.position));
        BOOST_TEST(d2.box < 1e-10);
        BOOST_TEST(d2.position < 1e-9);
      }
    }
  }
}

// ke_of = "non_rattlers": the stop rule measures the KE of the particles with at least 4
// contacts. The LAMMPS-jammed packing holds a few rattlers in free flight (KE_trans/N 9.9e-13 in
// all, 2.4e-15 per non-rattler): held by nph tri, the rule on all particles does not stop within
// 3000 steps at ke_tol 5e-13, the rule on the non-rattlers does, and the exported deck (compute
// contact/atom, ke/atom) halts at the same step in lmp, in the same state.
BOOST_AUTO_TEST_CASE(non_rattler_stop_rule_leaves_the_rattlers_out_in_both_engines) {
  TempDir tmp("jampack_run_non_rattlers");
  auto case_text = [](const std::string& ke_of) {
    return std::string(kFrictional) +
           "[initial]\nfile = \"" JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data\"\n"
           "[[stage]]\nkind = \"compress\"\nbarostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\n"
           "ptemp = 0.01\ndrag = 0.2\npressure = 1e-5\nke_tol = 5e-13\np_tol = 0.05\ncheck_every = 100\n"
           "max_steps = 3000\nke_of = \"" + ke_of + "\"\n[output]\nthermo_every = 1000\n";
  };
  std::int64_t stopped_at = 0;
  for (const std::string ke_of : {"all", "non_rattlers"}) {
    write_bytes(tmp / (ke_of + ".toml"), case_text(ke_of));
    const auto r = run_jampack(fmt::format("run {} -o {} --no-check --threads 2", tmp / (ke_of + ".toml"),
                                           tmp / ke_of));
    BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
    const std::string log = read_bytes(tmp / (ke_of + "/run.log"));
    BOOST_TEST_CONTEXT(ke_of) {
      if (ke_of == "all") {
        BOOST_TEST(contains(log, "max_steps reached (3000 steps)"), log);
      } else {
        const auto at = log.find("converged at step ");
        BOOST_REQUIRE_MESSAGE(at != std::string::npos, log);
        stopped_at = std::stoll(log.substr(at + 18));
        BOOST_TEST(contains(log, "KE_trans/N of the non-rattlers"));
        BOOST_TEST(stopped_at > 100);  // not at the first check: the barostat's start stirs the backbone
        BOOST_TEST(stopped_at < 3000);
      }
    }
  }
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` (Debian package lammps) is not installed; the exported rule did not run");
    return;
  }
  const Snapshot lmp = lammps_end_of(tmp / "non_rattlers.toml", tmp / "deck");
  const Snapshot jp = io::read_snapshot(tmp / "non_rattlers/final.data");
  BOOST_TEST(lmp.step == stopped_at);  // write_data's timestep: the stage's steps (reset_timestep 0)
  const StateDifference d = compare_states(lmp, jp);
  BOOST_TEST(d.box < 1e-10);
  BOOST_TEST(d.position < 1e-9);
}

// A relax stage with ke_tol ("until the kinetic energy vanished"): jampack stops at the first
// check_every-th step with KE_trans/N < ke_tol, and the exported deck's fix halt stops lmp at the
// same step, in the same state.
BOOST_AUTO_TEST_CASE(relax_until_the_kinetic_energy_vanishes_in_both_engines) {
  TempDir tmp("jampack_run_relax_ke");
  write_bytes(tmp / "case.toml", std::string(kFrictional) +
                                     "[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n"
                                     "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 100000\nke_tol = 1e-10\n"
                                     "check_every = 10\n[output]\nthermo_every = 1000\n");
  const auto r = run_jampack(fmt::format("run {} -o {} --no-check --threads 1", tmp / "case.toml", tmp / "A"));
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string log = read_bytes(tmp / "A/run.log");
  const auto at = log.find("kinetic energy vanished at step ");
  BOOST_REQUIRE_MESSAGE(at != std::string::npos, log);
  const std::int64_t stopped_at = std::stoll(log.substr(at + 32));
  BOOST_TEST(stopped_at % 10 == 0);
  BOOST_TEST(stopped_at > 10);
  BOOST_TEST(stopped_at < 100000);
  // The stage end row holds the KE below the tolerance.
  const auto rows = read_csv(tmp / "A/thermo.csv");
  BOOST_TEST(rows.rows.back()[3] < 1e-10);  // ke_trans of the stage end row
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` (Debian package lammps) is not installed; the exported rule did not run");
    return;
  }
  const Snapshot lmp = lammps_end_of(tmp / "case.toml", tmp / "deck");
  const Snapshot jp = io::read_snapshot(tmp / "A/final.data");
  BOOST_TEST(lmp.step == stopped_at);
  const StateDifference d = compare_states(lmp, jp);
  BOOST_TEST(d.position < 1e-9);
}

// export lammps --create-atoms: LAMMPS places the random start itself (no initial.data), for a
// start of any size. Run by lmp: N spheres, the cube at phi0 exactly (monodisperse), the stages
// run to their end; polydisperse diameters inside [d(1-p), d(1+p)] with the mean d within 4
// standard errors. A file start cannot be placed by LAMMPS and is refused.
BOOST_AUTO_TEST_CASE(exported_deck_places_the_random_start_itself_with_create_atoms) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` (Debian package lammps) is not installed");
    return;
  }
  for (const double p : {0.0, 0.2}) {
    BOOST_TEST_CONTEXT("polydispersity " << p) {
      TempDir tmp("jampack_run_create_atoms");
      std::string head = kFrictional;
      head.replace(head.find("[run]"), 5, fmt::format("polydispersity = {}\n[run]", p));
      write_bytes(tmp / "case.toml",
                  head + "[initial]\nkind = \"random\"\nn = 500\nphi0 = 0.05\n" + kRelax +
                      compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\n", 500) +
                      "[output]\nthermo_every = 100\n");
      const auto e = run_jampack("export lammps " + (tmp / "case.toml") + " " + (tmp / "deck") + " --create-atoms");
      BOOST_REQUIRE_MESSAGE(e.status == 0, e.output);
      BOOST_TEST(!fs::exists(tmp / "deck/initial.data"));
      BOOST_TEST(contains(read_bytes(tmp / "deck/in.lammps"), "create_atoms    1 random 500 "));
      const auto l = run_shell("cd '" + (tmp / "deck") + "' && lmp -in in.lammps -log log.lammps -screen none");
      BOOST_REQUIRE_MESSAGE(l.status == 0, "lmp failed: " << l.output << read_bytes(tmp / "deck/log.lammps"));
      const Snapshot end = io::read_snapshot(tmp / "deck/final.data");
      BOOST_REQUIRE_EQUAL(end.particles.size(), 500u);
      BOOST_TEST(end.box.xy() != 0.0);  // a prism: nph tri moved the tilts
      double mean = 0;
      for (double r : end.particles.radius) {
        BOOST_TEST(2 * r >= 1 - p - 1e-12);
        BOOST_TEST(2 * r <= 1 + p + 1e-12);
        mean += 2 * r / 500;
      }
      BOOST_TEST(std::fabs(mean - 1) <= 4 * (2 * p / std::sqrt(12.0)) / std::sqrt(500.0) + 1e-15);
      // The first thermo row of the relax stage: phi = phi0 (p = 0: the cube's edge is exact).
      std::istringstream log(read_bytes(tmp / "deck/log.lammps"));
      double phi = -1, first_row_volume = -1;
      for (std::string line; std::getline(log, line);)
        if (line.find("Step") != std::string::npos && line.find("v_jp_phi") != std::string::npos) {
          std::getline(log, line);
          std::istringstream row(line);
          std::vector<double> v{std::istream_iterator<double>(row), std::istream_iterator<double>()};
          BOOST_REQUIRE(v.size() >= 12u);
          phi = v[11];
          first_row_volume = v[10];
          break;
        }
      if (p == 0) BOOST_TEST(phi == 0.05, boost::test_tools::tolerance(1e-12));
      else BOOST_TEST(phi == 0.05, boost::test_tools::tolerance(0.05));  // <d^3> of 500 samples
      // The deck's phi is that of the actual diameters: sum of (pi/6) d^3 over the box volume
      // of that row (the diameters do not change in the run).
      double spheres = 0;
      for (double r : end.particles.radius) spheres += 4.0 / 3.0 * M_PI * r * r * r;
      BOOST_TEST(phi == spheres / first_row_volume, boost::test_tools::tolerance(1e-12));
    }
  }
  TempDir tmp("jampack_run_create_atoms_file");
  write_bytes(tmp / "case.toml", std::string(kFrictional) + "[initial]\nfile = \"" JAMPACK_SOURCE_DIR
                                 "/tests/data/jam_N1000_mus0.3.data\"\n" + kRelax);
  const auto r = run_jampack("export lammps " + (tmp / "case.toml") + " " + (tmp / "deck") + " --create-atoms");
  BOOST_TEST(r.status == 2);
  BOOST_TEST(contains(r.output, "LAMMPS can place only a random start"), r.output);
}

BOOST_AUTO_TEST_CASE(exported_pair_coeff_is_the_granular_law) {
  InteractionParams p;
  p.kn = 1.0;
  p.gamma_n = 0.5;
  BOOST_TEST(io::granular_pair_coeff(p) == "hooke 1 0.5 tangential linear_nohistory 0 0 damping mass_velocity");
  p.tangential = Tangential::linear_history;
  p.kt = 2.0 / 7.0;
  p.xgamma_t = 0.5;
  p.mu_s = 0.3;
  p.rolling = Rolling::sds;
  p.k_roll = 2.0 / 7.0;
  p.gamma_roll = 0.125;
  p.mu_roll = 0.3;
  p.twisting = Twisting::sds;
  p.k_twist = 0.0179;
  p.gamma_twist = 0.0078125;
  p.mu_twist = 0.075;
  BOOST_TEST(io::granular_pair_coeff(p) ==
             "hooke 1 0.5 tangential linear_history 0.2857142857142857 0.5 0.3 rolling sds "
             "0.2857142857142857 0.125 0.3 twisting sds 0.0179 0.0078125 0.075 damping mass_velocity");
  p.damping = Damping::viscoelastic;
  p.limit_damping = true;
  p.rolling = Rolling::none;
  p.twisting = Twisting::marshall;
  BOOST_TEST(io::granular_pair_coeff(p) ==
             "hooke 1 0.5 tangential linear_history 0.2857142857142857 0.5 0.3 twisting marshall "
             "damping viscoelastic limit_damping");
}

// Frictionless, undamped Hooke spheres under nph aniso (drag 0, no chain): the MTK extended
// energy H = KE_trans + PE + P (V - V0) + sum_a 1/2 W eps_dot_a^2 is a constant of the motion;
// velocity Verlet with the symmetric splitting keeps it to O(dt^2) without drift.
BOOST_AUTO_TEST_CASE(mtk_extended_energy_is_conserved_without_damping) {
  TempDir tmp("jampack_run_mtk");
  write_bytes(tmp / "case.toml", R"([interaction]
kn = 1.0
damping = "velocity"
gamma_n = 0.0
[particles]
diameter = 1.0
density = 1.909859317102744
[run]
dt = 0.01
seed = 3
[initial]
kind = "random"
n = 200
phi0 = 0.5
[[stage]]
kind = "relax"
gamma = 1.0
steps = 3000
[[stage]]
kind = "compress"
barostat = "nose_hoover"
couple = "aniso"
pressure = 0.02
pdamp = 5.0
ptemp = 0.01
ke_tol = 1e-30
p_tol = 1e-30
max_steps = 20000
[output]
thermo_every = 100000
)");
  const Protocol protocol = read_protocol(tmp / "case.toml");
  sim::RunState state;
  state.snapshot = sim::random_start(200, 0.5, protocol.scene.particles, protocol.seed);
  state.mass = sphere_masses(state.snapshot.particles, protocol.scene.particles.density);
  sim::Run run(sim::SceneLaw(protocol.scene), protocol.scene.dt, "fast", 0.1, 1, state);
  const double V0 = state.snapshot.box.volume();  // relax keeps the volume
  const double P = protocol.stages[1].pressure;
  // PE = sum over touching pairs 1/2 k delta^2 (all pairs, minimum image).
  auto potential = [&](const Snapshot& s) {
    const Particles& p = s.particles;
    double e = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const Eigen::Vector3d d(p.position[3 * i] - p.position[3 * j], p.position[3 * i + 1] - p.position[3 * j + 1],
                                p.position[3 * i + 2] - p.position[3 * j + 2]);
        const double delta = p.radius[i] + p.radius[j] - s.box.minimum_image(d).norm();
        if (delta > 0) e += 0.5 * delta * delta;
      }
    return e;
  };
  struct Energy : sim::RunObserver {
    std::function<double(const sim::RunState&, const sim::ProtocolPosition&)> h;
    std::vector<double> values;
    bool keep_going(const sim::RunState& s, const sim::ProtocolPosition& pos) override {
      if (pos.stage == 1 && pos.stage_step % 200 == 0) values.push_back(h(s, pos));
      return true;
    }
  } observer;
  observer.h = [&](const sim::RunState& s, const sim::ProtocolPosition& pos) {
    const sim::KineticSums k = sim::kinetic_sums(s.snapshot.particles, s.mass, true);
    double box_ke = 0;
    for (int a = 0; a < 3; ++a)
      box_ke += 0.5 * pos.nose_hoover.omega_dot[a] * pos.nose_hoover.omega_dot[a] * pos.nose_hoover.omega_mass[a];
    return k.translational + k.rotational + potential(s.snapshot) + P * (s.snapshot.box.volume() - V0) + box_ke;
  };
  sim::ProtocolPosition position;
  sim::run_protocol(protocol, run, position, observer);
  BOOST_REQUIRE(observer.values.size() >= 90);
  const double h0 = observer.values.front();
  double worst = 0;
  for (double h : observer.values) worst = std::max(worst, std::fabs(h - h0));
  // The energy that moved: the PV work done on the box.
  const double scale = P * std::fabs(state.snapshot.box.volume() - V0);
  BOOST_TEST_MESSAGE(fmt::format("MTK energy: H0 = {:.10g}, max |H - H0| = {:.3e}, P |dV| = {:.3e}, "
                                 "volume {:.6g} -> {:.6g}",
                                 h0, worst, scale, V0, state.snapshot.box.volume()));
  BOOST_TEST(scale > 0.1);           // the box did real work
  BOOST_TEST(worst < 2e-3 * scale);  // and the extended energy stayed put
}

// Starting from a packing jammed by LAMMPS at P = 1e-5 (tests/data), nph tri at the same target
// keeps the pressure there and the volume within 0.1 %.
BOOST_AUTO_TEST_CASE(barostat_holds_the_pressure_of_a_jammed_packing) {
  TempDir tmp("jampack_run_hold");
  write_bytes(tmp / "case.toml", std::string(kFrictional) +
                                     "[initial]\nfile = \"" JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data\"\n" +
                                     compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\n"
                                              "ptemp = 0.01\ndrag = 0.2\n", 4000) +
                                     "[output]\nthermo_every = 1000\n");
  const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --no-check");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const Snapshot start = io::read_snapshot(JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data");
  const Snapshot end = io::read_snapshot(tmp / "out/final.data");
  BOOST_TEST(std::fabs(end.box.volume() / start.box.volume() - 1) < 1e-3);
  std::istringstream rows(data_lines(tmp / "out/thermo.csv"));
  std::string header, line, last;
  std::getline(rows, header);
  while (std::getline(rows, line)) last = line;
  std::vector<double> v;
  std::stringstream ls(last);
  for (std::string f; std::getline(ls, f, ',');) v.push_back(std::stod(f));
  BOOST_REQUIRE_EQUAL(v.size(), 22u);
  const double p = (v[5] + v[6] + v[7]) / 3;
  BOOST_TEST_MESSAGE(fmt::format("held: P = {:.6g}, phi = {:.6f}, Z = {:.4f}", p, v[12], v[13]));
  BOOST_TEST(std::fabs(p / 1e-5 - 1) < 0.02);
  BOOST_TEST(v[13] > 4.0);  // still a contact network
}

// Viscous relaxation at constant volume of 1000 random centres at phi0 = 0.3 (a quarter of them
// overlapping, some nearly coincident): no blow-up, everything comes to rest. Frictionless
// spheres separate completely; frictional ones may keep a few small clusters that their
// tangential springs hold together (a static frictional cluster, as LAMMPS keeps it too).
BOOST_AUTO_TEST_CASE(relax_removes_the_overlaps_of_a_dense_random_start) {
  struct Law {
    const char* name;
    std::string text;
    double z_kept, p_kept;  // the most of the start's Z and P allowed to remain
  };
  const std::string frictionless = std::string(kFrictional).replace(
      std::string(kFrictional).find("tangential"), std::string("tangential = \"linear_history\"\nkt = "
      "0.2857142857142857\nxgamma_t = 0.5\nmu_s = 0.3\n").size(), "");
  for (const Law& law : {Law{"frictional", kFrictional, 0.05, 0.02}, Law{"frictionless", frictionless, 0.01, 1e-12}}) {
    BOOST_TEST_CONTEXT(law.name) {
      TempDir tmp("jampack_run_relax");
      write_bytes(tmp / "case.toml", law.text +
                                         "[initial]\nkind = \"random\"\nn = 1000\nphi0 = 0.3\n"
                                         "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 3000\n"
                                         "[output]\nthermo_every = 1000\n");
      const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --no-check");
      BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
      // First row: the random start; last: after the relaxation.
      std::istringstream in(data_lines(tmp / "out/thermo.csv"));
      std::string header, first, line, last;
      std::getline(in, header);
      std::getline(in, first);
      while (std::getline(in, line)) last = line;
      auto field = [](const std::string& row, int k) {
        std::stringstream s(row);
        std::string f;
        for (int i = 0; i <= k; ++i) std::getline(s, f, ',');
        return std::stod(f);
      };
      const double p_first = (field(first, 5) + field(first, 6) + field(first, 7)) / 3;
      const double p_last = (field(last, 5) + field(last, 6) + field(last, 7)) / 3;
      BOOST_TEST_MESSAGE(fmt::format("relax, {}: Z {} -> {}, P {:.3e} -> {:.3e}, KE/N -> {:.3e}", law.name,
                                     field(first, 13), field(last, 13), p_first, p_last, field(last, 3)));
      BOOST_TEST(field(first, 13) > 0.5);                       // z_mean of the random start
      BOOST_TEST(field(last, 13) <= law.z_kept * field(first, 13));
      BOOST_TEST(p_last <= law.p_kept * p_first);
      BOOST_TEST(field(last, 3) < 1e-12);                        // at rest
      BOOST_TEST(std::fabs(field(last, 12) - 0.3) < 1e-12);      // at constant volume
    }
  }
}

// Above sim::parallel_pass_min_particles every pass of a step (the integrator's and the force
// kernel's) runs on the team; below it all of them run on the calling thread whatever --threads
// says (core/parallel_for.hpp), so only states above it can tell one thread from two.
BOOST_AUTO_TEST_CASE(one_and_two_threads_give_the_same_bits) {
  TempDir tmp("jampack_run_threads");
  const long large = sim::parallel_pass_min_particles + 2000;
  for (const auto& [n, steps] : {std::pair<long, int>{large, 1000}}) {
    const std::string dir = fmt::format("n{}", n);
    write_bytes(tmp / (dir + ".toml"),
                std::string(kFrictional) +
                    fmt::format("[initial]\nkind = \"random\"\nn = {}\nphi0 = 0.05\n", n) + kRelax +
                    compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\n"
                             "ptemp = 0.01\ndrag = 0.2\npchain = 2\n", steps) +
                    "[output]\nthermo_every = 100\n");
    for (int t : {1, 2}) {
      const auto r = run_jampack(fmt::format("run {} -o {} --no-check --threads {}", tmp / (dir + ".toml"),
                                             tmp / fmt::format("{}_t{}", dir, t), t));
      BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
    }
    const std::string a = data_lines(tmp / (dir + "_t1/thermo.csv")),
                      b = data_lines(tmp / (dir + "_t2/thermo.csv"));
    BOOST_TEST_CONTEXT("N = " << n) {
      BOOST_TEST(a.size() > 1000u);
      BOOST_TEST(a == b);
      BOOST_TEST(data_lines(tmp / (dir + "_t1/final.data")) == data_lines(tmp / (dir + "_t2/final.data")));
    }
  }
}

// final.h5 is written in id order; the neighbour list's reference positions it carries (one per
// particle, so that a continued run rebuilds that list) must be permuted with the particles: each
// particle's reference lies near it (half a skin in the frame of the box the list was built in,
// plus the box's deformation since, well under a diameter here), whereas references left in the
// run's cell order would be other particles' positions, several diameters away.
BOOST_AUTO_TEST_CASE(final_state_keeps_the_list_reference_in_the_particles_order) {
  TempDir tmp("jampack_run_list_order");
  write_bytes(tmp / "case.toml", std::string(kFrictional) + kRandom300 + kRelax +
                                     compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\n"
                                              "ptemp = 0.01\ndrag = 0.2\n", 1500));
  const auto r = run_jampack(fmt::format("run {} -o {} --no-check --threads 2 --skin 0.1",
                                         tmp / "case.toml", tmp / "out"));
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const Snapshot s = io::read_snapshot(tmp / "out/final.h5");
  const auto& x = s.particles.position;
  const auto& ref = s.list_reference_position;
  BOOST_REQUIRE_EQUAL(ref.size(), x.size());
  BOOST_TEST(s.list_skin == 0.1);
  double worst = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const Eigen::Vector3d d(x[3 * i] - ref[3 * i], x[3 * i + 1] - ref[3 * i + 1], x[3 * i + 2] - ref[3 * i + 2]);
    worst = std::max(worst, s.box.minimum_image(d).norm());
  }
  BOOST_TEST(worst < 0.5);
  // Ids ascending: the id order of the files a run writes.
  BOOST_TEST(std::is_sorted(s.particles.id.begin(), s.particles.id.end()));
}

// The run's particle order is canonical (cell order of the list's positions, by id within a cell;
// id order for the reference kernel: sim/spatial_sort.hpp), so the row order of the input file
// does not reach the results: the same packing with its Atoms and Velocities rows reversed runs
// to the same bits, through list rebuilds (P = 1e-3 compresses the 1e-5 packing) and re-sorts.
BOOST_AUTO_TEST_CASE(input_row_order_does_not_change_the_bits) {
  TempDir tmp("jampack_run_row_order");
  const std::string original = read_bytes(JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data");
  // Reverse the rows of every section (blank line, header, blank line, rows).
  std::istringstream in(original);
  std::string line, reversed;
  std::vector<std::string> rows;
  bool in_section = false;
  auto flush = [&] {
    for (auto it = rows.rbegin(); it != rows.rend(); ++it) reversed += *it + "\n";
    rows.clear();
  };
  while (std::getline(in, line)) {
    if (line.rfind("Atoms", 0) == 0 || line.rfind("Velocities", 0) == 0) {
      flush();
      in_section = true;
      reversed += line + "\n";
    } else if (in_section && !line.empty()) {
      rows.push_back(line);
    } else {
      if (in_section && !rows.empty()) flush();
      reversed += line + "\n";
    }
  }
  flush();
  BOOST_REQUIRE(reversed.size() == original.size() + (original.back() == '\n' ? 0 : 1));
  BOOST_REQUIRE(reversed != original);
  write_bytes(tmp / "reversed.data", reversed);
  for (const char* kernel : {"fast", "reference"}) {
    BOOST_TEST_CONTEXT("kernel " << kernel) {
      std::string out[2];
      for (int k = 0; k < 2; ++k) {
        const std::string data = k == 0 ? JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data"
                                        : std::string(tmp / "reversed.data");
        const std::string name = fmt::format("{}_{}", kernel, k);
        write_bytes(tmp / (name + ".toml"),
                    std::string(kFrictional) + "[initial]\nfile = \"" + data + "\"\n" +
                        "[[stage]]\nkind = \"compress\"\nbarostat = \"nose_hoover\"\ncouple = "
                        "\"tri\"\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\npressure = 1e-3\n"
                        "ke_tol = 1e-30\np_tol = 1e-30\nmax_steps = 300\n[output]\nthermo_every = 10\n");
        const auto r = run_jampack(fmt::format("run {} -o {} --no-check --threads 2 --kernel {}",
                                               tmp / (name + ".toml"), tmp / name, kernel));
        BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
        out[k] = data_lines(tmp / (name + "/thermo.csv")) + data_lines(tmp / (name + "/final.data"));
      }
      BOOST_TEST(out[0].size() > 10000u);
      BOOST_TEST(out[0] == out[1]);
    }
  }
}

BOOST_AUTO_TEST_CASE(random_start_is_reproducible_and_at_phi0) {
  ParticleParams pp;
  pp.polydispersity = 0.2;
  const Snapshot a = sim::random_start(500, 0.02, pp, 99), b = sim::random_start(500, 0.02, pp, 99),
                 c = sim::random_start(500, 0.02, pp, 100);
  BOOST_TEST(a.particles.position == b.particles.position);
  BOOST_TEST(a.particles.radius == b.particles.radius);
  BOOST_TEST(a.particles.position != c.particles.position);
  BOOST_TEST(std::fabs(sim::packing_fraction(a.particles, a.box) - 0.02) < 1e-14);
  double rmin = 1, rmax = 0;
  for (double r : a.particles.radius) rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  BOOST_TEST(rmin >= 0.4);
  BOOST_TEST(rmax <= 0.6);
  BOOST_TEST(rmax - rmin > 0.15);  // really polydisperse
  for (std::size_t k = 0; k < a.particles.position.size(); ++k) {
    BOOST_TEST(a.particles.position[k] >= 0);
    BOOST_TEST(a.particles.position[k] < a.box.lx());
  }
}

BOOST_AUTO_TEST_CASE(bad_protocols_are_refused_naming_stage_and_key) {
  TempDir tmp("jampack_run_bad");
  const std::string head = std::string(kFrictional) + kRandom300;
  const std::string good_compress =
      "[[stage]]\nkind = \"compress\"\npressure = 1e-5\npdamp = 12.0\nptemp = 0.01\nke_tol = 1e-12\n"
      "p_tol = 1e-3\nmax_steps = 100\n";
  struct Bad {
    std::string text, expect;
  };
  const std::vector<Bad> bad = {
      {std::string(kFrictional) + kRelax, "[initial] kind missing"},
      {head, "no [[stage]] table"},
      {head + "[stage]\nkind = \"relax\"\n", "array of tables"},
      {head + "[[stage]]\nkind = \"shake\"\n", "[stage 1 (shake)] kind = \"shake\"; expected \"relax\", \"compress\", \"shear\" or \"pour\""},
      {head + kRelax + "[[stage]]\nkind = \"compress\"\npressure = 1e-5\npdamp = 12.0\nke_tol = 1e-12\n"
                       "p_tol = 1e-3\nmax_steps = 100\n",
       "[stage 2 (compress)] ptemp missing"},
      {head + kRelax + good_compress + "drag = 1000.0\n", "[stage 2 (compress)] drag = 1000"},
      {head + good_compress + "pdamp2 = 3\n", "[stage 1 (compress)] pdamp2 is not a known key"},
      {head + good_compress + "couple = \"xyz\"\n", "[stage 1 (compress)] couple = \"xyz\"; expected one of"},
      {head + good_compress + "ke_of = \"backbone\"\n",
       "[stage 1 (compress)] ke_of = \"backbone\"; expected one of \"all\", \"non_rattlers\""},
      {head + "[[stage]]\nkind = \"compress\"\nbarostat = \"berendsen\"\ncouple = \"tri\"\npressure = 1e-5\n"
              "pdamp = 12.0\nke_tol = 1e-12\np_tol = 1e-3\nmax_steps = 100\n",
       "[stage 1 (compress)] couple = \"tri\"; expected one of \"aniso\", \"iso\""},
      {head + "[[stage]]\nkind = \"relax\"\ngamma = 100.0\nsteps = 10\n", "[stage 1 (relax)] gamma = 100 with dt = 0.03"},
      {head + "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = -5\n", "[stage 1 (relax)] steps = -5 is out of range"},
      {head + good_compress + "[output]\nsnapshots = [200, 100]\n", "[output] snapshots entry 2"},
      {std::string(kFrictional) + "[initial]\nkind = \"random\"\nn = 0\nphi0 = 0.1\n" + kRelax, "[initial] n = 0 is out of range"},
      {std::string(kFrictional) + "[initial]\nkind = \"random\"\nn = 10\nphi0 = 0.9\n" + kRelax, "[initial] phi0 = 0.9 is out of range"},
      {std::string(kFrictional) + "[initial]\nfile = \"nowhere.data\"\n" + kRelax, "does not exist"},
      {std::string(kFrictional) + "[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.4\n" + good_compress,
       "[stage 1 (compress)] starts with an overlap of"},
  };
  for (std::size_t k = 0; k < bad.size(); ++k) {
    const std::string path = tmp / fmt::format("bad{}.toml", k);
    write_bytes(path, bad[k].text);
    const auto r = run_jampack("run " + path + " -o " + (tmp / "out"));
    BOOST_TEST_CONTEXT(bad[k].expect) {
      BOOST_TEST(r.status == 2);
      BOOST_TEST(contains(r.output, bad[k].expect), r.output);
      BOOST_TEST(contains(r.output, path));
    }
  }
}

// A run stopped by SIGTERM writes its checkpoint and ends by the signal (143); continued with
// --restart (and another thread count), twice, it ends exactly where the uninterrupted run ends:
// the same thermo.csv rows and the same final state, bit for bit. On a jammed packing under nph
// tri, so that springs, the neighbour list of a moving box and the barostat all carry over.
BOOST_AUTO_TEST_CASE(restart_after_two_signals_continues_bit_for_bit) {
  TempDir tmp("jampack_run_restart");
  write_bytes(tmp / "case.toml",
              std::string(kFrictional) +
                  "[initial]\nfile = \"" JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data\"\n" +
                  "[[stage]]\nkind = \"relax\"\ngamma = 0.0\nsteps = 300\n" +
                  compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\nptemp = 0.01\n"
                           "drag = 0.2\npchain = 2\n", 12000) +
                  "[output]\nthermo_every = 250\ncheckpoint_every_steps = 400\n"
                  "snapshots = [1000, 4000, 8000]\n");
  const auto full = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "A") + " --no-check --threads 2");
  BOOST_REQUIRE_MESSAGE(full.status == 0, full.output);
  // Starts `jampack ARGS` in B, waits for B/checkpoint.h5 and sends SIGTERM; returns the status.
  const auto interrupted = [&](const std::string& args) {
    const std::string script = fmt::format(
        "cd '{}' && {} {} > B.out 2>&1 & pid=$!; "
        "while [ ! -f '{}/B/checkpoint.h5' ] && kill -0 $pid 2>/dev/null; do sleep 0.02; done; "
        "kill -TERM $pid; wait $pid; echo \"status=$?\"",
        tmp.path.string(), JAMPACK_BINARY, args, tmp.path.string());
    return run_shell(script);
  };
  const auto first = interrupted("run case.toml -o B --no-check --threads 2");
  BOOST_REQUIRE_MESSAGE(contains(first.output, "status=143"), first.output << read_bytes(tmp / "B.out"));
  fs::rename(tmp / "B/checkpoint.h5", tmp / "B/first.h5");
  const auto second = interrupted("run case.toml -o B --no-check --threads 1 --restart B/first.h5");
  BOOST_REQUIRE_MESSAGE(contains(second.output, "status=143"), second.output << read_bytes(tmp / "B.out"));
  const auto last = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "B") +
                                " --no-check --threads 2 --restart " + (tmp / "B/checkpoint.h5"));
  BOOST_REQUIRE_MESSAGE(last.status == 0, last.output);
  const std::string log = read_bytes(tmp / "B/run.log");
  BOOST_TEST(contains(log, "stopped by signal 15"));
  BOOST_TEST(contains(log, "---- continued from"));
  const std::string a = data_lines(tmp / "A/thermo.csv"), b = data_lines(tmp / "B/thermo.csv");
  BOOST_TEST(a.size() > 2000u);
  BOOST_TEST(a == b);
  BOOST_TEST(data_lines(tmp / "A/final.data") == data_lines(tmp / "B/final.data"));
  // snapshots.h5: the same three frames (those an interrupted run wrote after its checkpoint are
  // cut by the restart and written again), in id order, at the run's step. Continued once more
  // from the first checkpoint, before any snapshot, the run cuts all three and writes them again.
  const auto again = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "B") +
                                 " --no-check --threads 1 --restart " + (tmp / "B/first.h5"));
  BOOST_REQUIRE_MESSAGE(again.status == 0, again.output);
  BOOST_TEST(data_lines(tmp / "B/thermo.csv") == a);
  for (long k = 0; k < 4; ++k) {
    io::ReadOptions o;
    o.frame = k;
    if (k == 3) {
      BOOST_CHECK_THROW(io::read_snapshot(tmp / "B/snapshots.h5", o), InputError);
      break;
    }
    const Snapshot fa = io::read_snapshot(tmp / "A/snapshots.h5", o), fb = io::read_snapshot(tmp / "B/snapshots.h5", o);
    // the run's steps continue the input file's (its step + 300 relax steps + the stage step)
    const std::int64_t input_step = io::read_snapshot(JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data").step;
    BOOST_TEST(fa.step == input_step + 300 + 1000 * (k == 0 ? 1 : 4 * k));
    BOOST_TEST(fb.step == fa.step);
    BOOST_TEST(fa.particles.position == fb.particles.position, boost::test_tools::per_element());
    BOOST_TEST(fa.particles.velocity == fb.particles.velocity, boost::test_tools::per_element());
    BOOST_TEST(std::is_sorted(fb.particles.id.begin(), fb.particles.id.end()));
  }
}

// The gate jampack run calls: the fast kernel against the reference under nph tri on the
// 300-sphere sample of a scene (sliding friction; all three frictions), in lockstep.
BOOST_AUTO_TEST_CASE(gate_compares_the_kernels_under_a_moving_box) {
  for (const bool all_three : {false, true}) {
    InteractionParams law;
    law.kn = 1.0;
    law.gamma_n = 0.2;
    law.tangential = Tangential::linear_history;
    law.kt = 2.0 / 7.0;
    law.xgamma_t = 0.5;
    law.mu_s = 0.3;
    if (all_three) {
      law.rolling = Rolling::sds;
      law.k_roll = 2.0 / 7.0;
      law.gamma_roll = 0.05;
      law.mu_roll = 0.3;
      law.twisting = Twisting::sds;
      law.k_twist = 2.0 / 7.0 / 16;
      law.gamma_twist = 0.05 / 16;
      law.mu_twist = 0.075;
    }
    const compare::KernelCheck k =
        compare::check_contact_kernel(sim::SceneLaw(law), ParticleParams{}, 0.03, 300, 400, 2, true);
    BOOST_TEST_CONTEXT(std::string(all_three ? "all three frictions" : "sliding friction")) {
      BOOST_TEST(k.moving_box_checked);
      BOOST_TEST(k.moving_box.same_contact_sets);
      BOOST_TEST(k.moving_box.volume_change > 1e-3);  // the box moved
      BOOST_TEST(k.moving_box.position_error < 1e-9);
      BOOST_TEST(k.moving_box.box_error < 1e-9);
      BOOST_TEST_MESSAGE(fmt::format("moving box: dV/V {:.3g}, |dx| {:.2e}, |dH| {:.2e}",
                                     k.moving_box.volume_change, k.moving_box.position_error,
                                     k.moving_box.box_error));
    }
  }
}

// --audit-contacts N: the whole packing's touching pairs recounted over all pairs every N steps
// against the kernel's count (a jammed packing under nph tri, where contacts open and close); and
// the recount itself on lattices of known contact numbers.
BOOST_AUTO_TEST_CASE(contact_audit_recounts_all_pairs_during_a_run) {
  const Snapshot sc = compare::simple_cubic(6, 1.0);
  Particles touching = sc.particles, apart = sc.particles;
  touching.radius.assign(touching.size(), 0.5005);  // each site touches its 6 neighbours
  apart.radius.assign(apart.size(), 0.4995);
  BOOST_TEST(compare::count_touching_pairs(sc.box, touching).touching == 3 * sc.particles.size());
  BOOST_TEST(compare::count_touching_pairs(sc.box, apart).touching == 0u);
  BOOST_TEST(compare::count_touching_pairs(sc.box, apart).ambiguous == 0u);
  TempDir tmp("jampack_run_audit");
  write_bytes(tmp / "case.toml",
              std::string(kFrictional) +
                  "[initial]\nfile = \"" JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data\"\n" +
                  compress("barostat = \"nose_hoover\"\ncouple = \"tri\"\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\n", 2000) +
                  "[output]\nthermo_every = 1000\n");
  const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --no-check --audit-contacts 250");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  BOOST_TEST(contains(read_bytes(tmp / "out/run.log"), "contact audit (--audit-contacts 250): 8 recounts of all pairs"),
             read_bytes(tmp / "out/run.log"));
}

// The step's fused passes under nph are the separate passes in turn, bit for bit: the drift
// (remap, x += dt v, remap) gives the same box, positions and strains; the first kick with the
// velocity scaling before it, the second with the scaling and the kinetic tensor after it.
BOOST_AUTO_TEST_CASE(fused_barostat_passes_are_the_separate_passes_bit_for_bit) {
  const Box box = Box::from_lammps(-3.0, 9.5, 0.5, 11.0, -1.0, 10.0, 2.5, -1.7, 1.2, "test box");
  Snapshot s = compare::random_configuration(3000, box, 41);
  Particles& p = s.particles;
  p.velocity.resize(3 * p.size());
  std::uint64_t state = 7;
  for (double& v : p.velocity) {  // deterministic velocities in [-0.5, 0.5)
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    v = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
  }
  StageSpec stage;
  stage.kind = StageKind::compress;
  stage.couple = Couple::tri;
  stage.pressure = 1e-5;
  stage.pdamp = 12;
  stage.ptemp = 0.01;
  const double dt = 0.03;
  const sim::NoseHooverBarostat barostat(stage, dt);
  sim::NoseHooverState a;
  barostat.setup(a, box, p.size());
  a.omega_dot = {3e-3, -2e-3, 1.5e-3, 4e-3, -5e-3, 2.5e-3};  // every component moving
  sim::NoseHooverState b = a;
  Box box_a = box, box_b = box;
  Particles pa = p, pb = p;
  barostat.remap_half(a, box_a, pa);
  sim::drift(pa, dt);
  barostat.remap_half(a, box_a, pa);
  barostat.remap_drift_remap(b, box_b, pb, dt);
  BOOST_TEST((box_a.matrix() == box_b.matrix()));
  BOOST_TEST((box_a.origin() == box_b.origin()));
  BOOST_TEST((a.omega == b.omega));
  BOOST_TEST((box_a.matrix() != box.matrix()));  // the box did move
  BOOST_TEST((pa.position == pb.position));

  // The kicks fused with the velocity scaling (and, after the second, the kinetic tensor): the
  // separate passes, bit for bit, with and without spins.
  for (const sim::Rotation rotation : {sim::Rotation::on, sim::Rotation::off}) {
    Particles qa = pa, qb = pa;
    qa.force = qa.velocity;  // any forces and torques
    for (double& f : qa.force) f *= 0.3;
    qa.omega.assign(3 * qa.size(), 0.01);
    qa.torque = qa.force;
    qb = qa;
    const std::vector<double> mass(qa.size(), 1.0);
    const Eigen::Matrix3d virial = 0.5 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d kinetic = sim::kinetic_sums(qa, mass, true).tensor;
    sim::NoseHooverState ca = a, cb = a;
    barostat.first_half(ca, box_a, qa, kinetic, virial);
    sim::half_kick(qa, mass, dt, rotation);
    barostat.first_half_and_kick(cb, box_a, qb, mass, kinetic, virial, dt, rotation);
    BOOST_TEST((qa.velocity == qb.velocity));
    BOOST_TEST((qa.omega == qb.omega));
    BOOST_TEST((ca.omega_dot == cb.omega_dot));
    sim::half_kick(qa, mass, dt, rotation);
    const Eigen::Matrix3d ka = barostat.second_half(ca, box_a, qa, mass, virial);
    const Eigen::Matrix3d kb = barostat.kick_and_second_half(cb, box_a, qb, mass, virial, dt, rotation);
    BOOST_TEST((qa.velocity == qb.velocity));
    BOOST_TEST((qa.omega == qb.omega));
    BOOST_TEST((ka == kb));
    BOOST_TEST((ca.omega_dot == cb.omega_dot));
    BOOST_TEST((ca.omega_dot != a.omega_dot));  // the barostat did move
  }
}
