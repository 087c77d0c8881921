// The shear stage of `jampack run` (sim/shear.hpp: LAMMPS fix deform):
//  * the case file's keys, the steps they imply, and the refusals of impossible values;
//  * the tilt follows fix deform's law exactly, row by row, and flips one step after it passes
//    half its box length; the lengths stay fixed at normal = "volume"; the strain column;
//  * the exported deck in LAMMPS ends where jampack ends: remap x through a flip, remap v (without
//    flip: LAMMPS 29Sep2021 wraps spheres at a remap-v flip without their velocity shift), and
//    normal = "pressure" (fix nph/sphere z beside fix deform);
//  * jampack's remap-v flip is a change of basis only: with and without it the same dynamics;
//  * the gate's sheared-box check (both kernels through a flip under remap v) agrees to rounding;
//  * a shear stage continued from its checkpoint ends bit for bit where an uninterrupted one ends.
#define BOOST_TEST_MODULE shear
#include <boost/test/unit_test.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "compare/contacts_compare.hpp"
#include "core/errors.hpp"
#include "core/io/snapshot_io.hpp"
#include "core/protocol.hpp"
#include "tests/fixtures.hpp"
#include "tests/state_difference.hpp"

using namespace jampack;
using namespace jampack::testing;

namespace {

bool have_lmp() { return std::system("command -v lmp > /dev/null 2>&1") == 0; }

// The LAMMPS-jammed N = 1000 packing (mu_s = 0.3, P = 1e-5) in the scene that made it.
const std::string kJammed = "[initial]\nfile = \"" JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data\"\n";

std::string shear_case(const std::string& stage_keys, int thermo_every = 100, const std::string& output = "") {
  return frictional_scene() + kJammed + "[[stage]]\nkind = \"shear\"\n" + stage_keys +
         fmt::format("[output]\nthermo_every = {}\n", thermo_every) + output;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(shear_stage)

BOOST_AUTO_TEST_CASE(the_case_file_states_the_shear_stage_and_refuses_impossible_values) {
  TempDir tmp("jampack_shear_keys");
  write_bytes(tmp / "ok.toml", shear_case("plane = \"yz\"\nrate = -2e-4\nstrain = 0.3\nremap = \"v\"\n"
                                          "normal = \"pressure\"\npressure = 1e-5\npdamp = 12.0\nptemp = 0.06\n"));
  const Protocol p = read_protocol(tmp / "ok.toml");
  BOOST_REQUIRE_EQUAL(p.stages.size(), 1u);
  const StageSpec& s = p.stages[0];
  BOOST_TEST((s.kind == StageKind::shear));
  BOOST_TEST((s.plane == ShearPlane::yz));
  BOOST_TEST(s.tilt_slot() == 3);
  BOOST_TEST(s.gradient_axis() == 2);
  BOOST_TEST(s.flow_axis() == 1);
  BOOST_TEST(s.steps == 50000);  // 0.3 / (2e-4 x 0.03)
  BOOST_TEST((s.remap == ShearRemap::v));
  BOOST_TEST(s.flip);
  BOOST_TEST((s.normal == ShearNormal::pressure));
  BOOST_TEST(s.ptemp == 0.06);
  BOOST_TEST(has_triclinic_stage(p));
  BOOST_TEST(has_shear_stage(p));

  struct Bad {
    const char* keys;
    const char* message;
  };
  const Bad bad[] = {
      {"rate = 0.0\nstrain = 1.0\n", "rate = 0: the box would not deform"},
      {"rate = 1.0\nstrain = 1.0\n", "a strain of 0.03 per step; expected |rate| <= 1e-2 / dt"},
      {"rate = 1e-5\nstrain = -1.0\n", "strain = -1 is out of range"},
      {"plane = \"xx\"\nrate = 1e-5\nstrain = 1.0\n", "plane"},
      {"rate = 1e-5\nstrain = 1.0\nnormal = \"pressure\"\n", "pressure missing"},
      {"rate = 1e-5\nstrain = 1.0\nremap = \"w\"\n", "remap"},
      {"rate = 1e-5\n", "strain missing"},
  };
  for (const Bad& b : bad) {
    BOOST_TEST_CONTEXT(b.keys) {
      write_bytes(tmp / "bad.toml", shear_case(b.keys));
      const std::string m = error_message<InputError>([&] { read_protocol(tmp / "bad.toml"); });
      BOOST_TEST(contains(m, "[stage 1 (shear)]"), m);
      BOOST_TEST(contains(m, b.message), m);
    }
  }
}

// xz(n) = xz0 + (n / S) (S dt rate Lz0), moved by Lx to the image nearest the current tilt; the
// flip is due once |xz(n)| > Lx / 2 and applied at step n + 1.
BOOST_AUTO_TEST_CASE(the_tilt_follows_fix_deform_and_flips_the_step_after_it_passes_half_the_box) {
  TempDir tmp("jampack_shear_law");
  const double rate = 8e-3, dt = 0.03, strain = 0.72;
  write_bytes(tmp / "case.toml", shear_case(fmt::format("plane = \"xz\"\nrate = {}\nstrain = {}\n", rate, strain), 1));
  const auto r = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --no-check --threads 1");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const Table t = read_csv(tmp / "out/thermo.csv");
  BOOST_TEST(contains(t.header, ",strain"));
  const auto step = column(t, "step"), xz = column(t, "xz"), lx = column(t, "lx"), lz = column(t, "lz"),
             vol = column(t, "volume"), eps = column(t, "strain"), pxz = column(t, "pxz");
  const long S = std::lround(strain / (rate * dt));
  BOOST_REQUIRE_EQUAL(static_cast<long>(step.size()), S + 1);
  const double xz0 = xz[0], Lx = lx[0], Lz = lz[0];
  const double stop = xz0 + static_cast<double>(S) * dt * rate * Lz;
  long flip_due = -1, flipped = -1;
  for (long n = 0; n <= S; ++n) {
    const double law = xz0 + (static_cast<double>(n) / static_cast<double>(S)) * (stop - xz0);
    const bool after_flip = flip_due >= 0 && n > flip_due;
    const double expected = after_flip ? law - Lx : law;
    BOOST_TEST_CONTEXT("step " << n) {
      BOOST_TEST(xz[n] == expected, boost::test_tools::tolerance(1e-12));
      BOOST_TEST(eps[n] == rate * dt * static_cast<double>(n), boost::test_tools::tolerance(1e-12));
      BOOST_TEST(lx[n] == Lx);  // normal = "volume": the lengths exactly as they were
      BOOST_TEST(lz[n] == Lz);
      BOOST_TEST(vol[n] == vol[0]);
    }
    if (flip_due < 0 && std::abs(law) > 0.5 * Lx) flip_due = n;
    if (flipped < 0 && n > 0 && xz[n] < xz[n - 1]) flipped = n;
  }
  BOOST_TEST(flip_due > 0);
  BOOST_TEST(flipped == flip_due + 1);  // (LAMMPS: pre_exchange of the next step)
  // Shearing in +x at the top: the packing resists, pxz < 0 (LAMMPS's sign), -pxz / pzz ~ mu.
  BOOST_TEST(pxz.back() < 0);
  BOOST_TEST(contains(read_bytes(tmp / "out/run.log"), fmt::format("steps done ({}), strain 0.72", S)));
}

BOOST_AUTO_TEST_CASE(the_exported_deck_in_lammps_ends_where_jampack_ends) {
  if (!have_lmp()) {
    BOOST_TEST_MESSAGE("SKIPPED: `lmp` (Debian package lammps) is not installed; the LAMMPS oracle of "
                       "the shear stage did not run");
    return;
  }
  // lees_edwards: remap v, whose wrapped spheres LAMMPS writes in the lattice of the box one step
  // back (it wraps at a reneighbouring, after the drift, in the box of the step before, which is
  // the box its forces and jampack's use); the positions are compared modulo that lattice.
  struct Variant {
    const char* name;
    std::string keys;
    bool lees_edwards;
    int flow, gradient;
    double rate;
  };
  const std::vector<Variant> variants = {
      {"remap x through a flip", "plane = \"xz\"\nrate = 8e-3\nstrain = 0.72\nremap = \"x\"\n", false, 0, 2, 8e-3},
      {"remap v, no flip", "plane = \"xz\"\nrate = 8e-3\nstrain = 0.72\nremap = \"v\"\nflip = false\n", true, 0, 2,
       8e-3},
      {"plane yz, negative rate, remap x (a yz flip moves xz by xy)", "plane = \"yz\"\nrate = -8e-3\nstrain = 0.72\n",
       false, 1, 2, -8e-3},
      {"plane xy, remap v, before its flip", "plane = \"xy\"\nrate = 4e-3\nstrain = 0.3\nremap = \"v\"\n", true, 0, 1,
       4e-3},
      {"normal pressure (nph z), remap x", "plane = \"xz\"\nrate = 4e-3\nstrain = 0.24\nnormal = \"pressure\"\n"
                                           "pressure = 2e-5\npdamp = 12.0\nptemp = 1e-3\n", false, 0, 2, 4e-3},
  };
  for (const Variant& v : variants) {
    BOOST_TEST_CONTEXT(v.name) {
      TempDir tmp("jampack_shear_oracle");
      write_bytes(tmp / "case.toml", shear_case(v.keys, 1000));
      const Snapshot lmp = lammps_end_of(tmp / "case.toml", tmp / "deck");
      const auto j = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "out") + " --no-check --threads 2");
      BOOST_REQUIRE_MESSAGE(j.status == 0, j.output);
      // (final.h5: the box as the run left it; final.data reduces a tilt beyond half a length to the
      // same lattice within LAMMPS's limits, which LAMMPS's flip = no run does not)
      const Snapshot jp = io::read_snapshot(tmp / "out/final.h5");
      const Snapshot start = io::read_snapshot(tmp / "deck/initial.data");
      StateDifference d = compare_states(lmp, jp);
      if (v.lees_edwards) {
        Snapshot lagged = lmp;
        Eigen::Matrix3d H = lmp.box.matrix();
        H(v.flow, v.gradient) -= v.rate * start.box.matrix()(v.gradient, v.gradient) * 0.03;
        lagged.box = Box::from_matrix(lmp.box.origin(), H);
        d.position = compare_states(lagged, jp).position;
      }
      BOOST_TEST_MESSAGE(fmt::format("{}: box {:.2e} relative, positions {:.2e}; tilts lmp {:.6g} {:.6g} {:.6g}, "
                                     "lz {:.10g} (start {:.10g})", v.name, d.box, d.position, lmp.box.xy(),
                                     lmp.box.xz(), lmp.box.yz(), lmp.box.lz(), start.box.lz()));
      BOOST_TEST(d.box < 1e-10);
      BOOST_TEST(d.position < 1e-9);
      // The box really sheared (and under normal = "pressure" its height moved).
      BOOST_TEST((lmp.box.matrix() - start.box.matrix()).cwiseAbs().maxCoeff() > 1.0);
    }
  }
}

// The flip changes the lattice basis and nothing else: the same run with and without it ends in the
// same state (positions to rounding, modulo the lattice), under remap v where LAMMPS's flip does not.
BOOST_AUTO_TEST_CASE(a_remap_v_flip_changes_the_basis_and_not_the_dynamics) {
  TempDir tmp("jampack_shear_flip");
  const std::string keys = "plane = \"xz\"\nrate = 8e-3\nstrain = 0.72\nremap = \"v\"\n";
  write_bytes(tmp / "flip.toml", shear_case(keys, 3000));
  write_bytes(tmp / "noflip.toml", shear_case(keys + "flip = false\n", 3000));
  for (const char* c : {"flip", "noflip"}) {
    const auto r = run_jampack(fmt::format("run {} -o {} --no-check --threads 1", tmp / (std::string(c) + ".toml"),
                                           tmp / c));
    BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  }
  const Snapshot a = io::read_snapshot(tmp / "flip/final.h5"), b = io::read_snapshot(tmp / "noflip/final.h5");
  BOOST_TEST(a.box.xz() == b.box.xz() - a.box.lx(), boost::test_tools::tolerance(1e-12));  // one flip
  const StateDifference d = compare_states(a, b);
  BOOST_TEST_MESSAGE(fmt::format("flip against no flip: positions {:.2e}", d.position));
  BOOST_TEST(d.position < 1e-9);
  const Table ta = read_csv(tmp / "flip/thermo.csv"), tb = read_csv(tmp / "noflip/thermo.csv");
  const auto pa = column(ta, "pxz"), pb = column(tb, "pxz");
  BOOST_TEST(pa.back() == pb.back(), boost::test_tools::tolerance(1e-8));
}

// The gate's sheared-box check on a sample of the scene: both kernels in lockstep through a flip
// under remap v (the images' velocity shift), the same contacts at every step.
BOOST_AUTO_TEST_CASE(both_kernels_agree_through_a_lees_edwards_flip) {
  TempDir tmp("jampack_shear_gate");
  write_bytes(tmp / "case.toml", shear_case("plane = \"xz\"\nrate = 1e-5\nstrain = 1.0\nremap = \"v\"\n"));
  const Protocol p = read_protocol(tmp / "case.toml");
  for (const ShearRemap remap : {ShearRemap::v, ShearRemap::x}) {
    StageSpec stage = p.stages[0];
    stage.remap = remap;
    const compare::KernelCheck k = compare::check_contact_kernel(sim::SceneLaw(p.scene), p.scene.particles,
                                                                  p.scene.dt, 300, 1000, 1, true, {}, &stage);
    BOOST_TEST(k.sheared_box_checked);
    BOOST_TEST(k.sheared_box.same_contact_sets);
    BOOST_TEST(k.sheared_box.flips >= 1);
    BOOST_TEST(std::abs(k.sheared_box.strain) == 0.7, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(k.sheared_box.position_error < 1e-9);
  }
}

// SIGTERM during a shear stage under remap v writes a checkpoint; --restart from it ends bit for bit
// where the uninterrupted run ends (the tilt law's end points, a due flip, the unwrapped velocities).
BOOST_AUTO_TEST_CASE(a_shear_stage_continues_bit_for_bit_from_its_checkpoint) {
  TempDir tmp("jampack_shear_restart");
  const std::string keys = "plane = \"xz\"\nrate = 8e-3\nstrain = 0.72\nremap = \"v\"\n";
  write_bytes(tmp / "case.toml", shear_case(keys, 100, "checkpoint_every_steps = 1000\n"));
  const auto whole = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "whole") + " --no-check --threads 1");
  BOOST_REQUIRE_MESSAGE(whole.status == 0, whole.output);
  // SIGTERM once the row of step 2000 is out (the flip is due near step 2080): the checkpoint is
  // of whatever step the signal met.
  const auto cut = run_interrupted_after_row(tmp / "case.toml", tmp / "part", "1,2000,");
  BOOST_TEST_MESSAGE(cut.output);
  const auto rest = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "part") + " --restart " +
                                (tmp / "part/checkpoint.h5") + " --no-check --threads 2");
  BOOST_REQUIRE_MESSAGE(rest.status == 0, rest.output);
  const Snapshot a = io::read_snapshot(tmp / "whole/final.h5"), b = io::read_snapshot(tmp / "part/final.h5");
  BOOST_TEST((a.box == b.box));
  BOOST_TEST(a.particles.position == b.particles.position, boost::test_tools::per_element());
  BOOST_TEST(a.particles.velocity == b.particles.velocity, boost::test_tools::per_element());
  // The last thermo row too (the continued thermo.csv appends after the checkpoint's rows).
  const Table ta = read_csv(tmp / "whole/thermo.csv"), tb = read_csv(tmp / "part/thermo.csv");
  BOOST_TEST(ta.rows.back() == tb.rows.back(), boost::test_tools::per_element());
}

// The shipped validation case (cases/shear): it loads, and its steps and frames are those its
// comment states (strain 1 at rate 2.3e-6: 14 492 754 steps, frames at 0, half and the end).
BOOST_AUTO_TEST_CASE(the_shipped_shear_case_loads_as_it_says) {
  const Protocol p = read_protocol(JAMPACK_SOURCE_DIR "/cases/shear/shear_mus0.3_N1000.toml");
  BOOST_REQUIRE_EQUAL(p.stages.size(), 1u);
  const StageSpec& s = p.stages[0];
  BOOST_TEST((s.kind == StageKind::shear));
  BOOST_TEST(s.steps == 14492754);
  BOOST_TEST((s.normal == ShearNormal::pressure));
  BOOST_TEST(s.pressure == 1e-5);
  BOOST_TEST(p.output.snapshots.back() == s.steps);
  BOOST_TEST((p.initial.kind == InitialSpec::Kind::file));
  // The jam-then-shear cases (tools/make_cases.py): relax, compress to P = 1e-5, shear at the same
  // pressure to strain 1 at rate 2.3e-6 (I = 1e-3), frames entering each stage, at half and at the end.
  for (const char* name : {"/cases/shear/jam_mus0.3_shear_N1000.toml", "/cases/shear/jam_all0.3_shear_N1000.toml",
                           "/cases/paper/jam_all0.3_shear_N1e7.toml"}) {
    BOOST_TEST_CONTEXT(name) {
      const Protocol q = read_protocol(std::string(JAMPACK_SOURCE_DIR) + name);
      BOOST_REQUIRE_EQUAL(q.stages.size(), 3u);
      BOOST_TEST((q.stages[1].kind == StageKind::compress));
      const StageSpec& sh = q.stages[2];
      BOOST_TEST((sh.kind == StageKind::shear));
      BOOST_TEST(sh.steps == 14492754);
      BOOST_TEST((sh.normal == ShearNormal::pressure));
      BOOST_TEST(sh.pressure == q.stages[1].pressure);
      BOOST_TEST(q.output.snapshots.back() == sh.steps);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
