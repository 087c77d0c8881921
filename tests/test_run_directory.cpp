// A `jampack run` directory holds one run (core/io/run_directory.hpp):
//  * a fresh run into a directory holding a run is refused (exit 6) naming the files and the ways
//    out; with --overwrite the earlier run is removed only once the new one has passed its checks
//    (a failed gate leaves it as it was), and then wholly (no stale snapshots.h5);
//  * a continuation refuses what does not match its checkpoint: another N, another case text,
//    a cut-short thermo.csv or another run's, a missing snapshots.h5, a run already complete;
//  * what needs no dynamics is refused before the gate and before any file changes (a box too
//    small for the list, --max-overlap below the overlaps of the target pressure, a relax stage of
//    0 steps, snapshot steps no compress stage reaches, dt beyond the lightest sphere's limit);
//  * snapshot step 0 is the state entering the compress stage;
//  * SIGINT during the gate says that no checkpoint exists yet.
#define BOOST_TEST_MODULE run_directory
#include <boost/test/unit_test.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/io/snapshot_io.hpp"
#include "tests/fixtures.hpp"

using namespace jampack;
using namespace jampack::testing;

namespace {

const char* const kRunFiles[] = {"thermo.csv", "final.h5", "final.data", "checkpoint.h5", "snapshots.h5", "run.log"};

// 300 frictional spheres from phi0 = 0.05: relax, then nph tri for `max_steps` steps (never
// converging), a row every 200 steps, a checkpoint every `checkpoint_every` steps of the run and
// the given snapshot steps.
std::string small_case(long max_steps = 700, const std::string& snapshots = "", long checkpoint_every = 200) {
  return frictional_scene() + "[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n" +
         "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 500\nzero_velocities = true\n" +
         "[[stage]]\nkind = \"compress\"\nbarostat = \"nose_hoover\"\ncouple = \"tri\"\n" +
         "pressure = 1e-5\npdamp = 12.0\nptemp = 0.01\ndrag = 0.2\nke_tol = 1e-30\np_tol = 1e-30\n" +
         fmt::format("max_steps = {}\n[output]\nthermo_every = 200\ncheckpoint_every_steps = {}\n", max_steps,
                     checkpoint_every) +
         (snapshots.empty() ? "" : "snapshots = " + snapshots + "\n");
}

std::map<std::string, std::string> run_files(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const char* name : kRunFiles)
    if (fs::exists(fs::path(dir) / name)) out[name] = read_bytes((fs::path(dir) / name).string());
  return out;
}

// Starts `jampack run CASE -o DIR ARGS`, waits for DIR/checkpoint.h5 and sends SIGTERM: a run
// stopped partway, with a checkpoint (the run's status 143 is returned in the output).
CommandResult interrupted_run(const std::string& case_file, const std::string& dir, const std::string& args = "") {
  return run_shell(fmt::format(
      "{} run {} -o {} --threads 1 {} > {}.out 2>&1 & pid=$!; "
      "while [ ! -f {}/checkpoint.h5 ] && kill -0 $pid 2>/dev/null; do sleep 0.02; done; "
      "kill -TERM $pid; wait $pid; echo \"status=$?\"",
      JAMPACK_BINARY, case_file, dir, args, dir, dir));
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_fresh_run_refuses_a_directory_holding_a_run_and_overwrite_replaces_it_whole) {
  TempDir tmp("jampack_rundir_occupied");
  write_bytes(tmp / "snap.toml", small_case(700, "[0, 400]"));
  write_bytes(tmp / "plain.toml", small_case(700));
  const auto a = run_jampack("run " + (tmp / "snap.toml") + " -o " + (tmp / "A") + " --threads 1 --no-check");
  BOOST_REQUIRE_MESSAGE(a.status == 0, a.output);
  const auto before = run_files(tmp / "A");
  BOOST_TEST(before.size() == 6u);

  // Refused up front: exit 6, the files named with the three ways out; nothing changed.
  const auto b = run_jampack("run " + (tmp / "plain.toml") + " -o " + (tmp / "A") + " --threads 1 --no-check");
  BOOST_TEST(b.status == 6, b.output);
  for (const char* part : {"holds an earlier run (thermo.csv, final.h5, final.data, checkpoint.h5, snapshots.h5, "
                           "run.log)", "another -o directory", "--restart", "--overwrite"})
    BOOST_TEST(contains(b.output, part), b.output);
  BOOST_TEST((run_files(tmp / "A") == before));

  // --overwrite whose gate fails: the earlier run is left exactly as it was (run.log included).
  const auto c = run_jampack("run " + (tmp / "plain.toml") + " -o " + (tmp / "A") +
                             " --threads 1 --overwrite --check-trajectory-tolerance 0");
  BOOST_TEST(c.status == 5, c.output);
  BOOST_TEST((run_files(tmp / "A") == before));

  // --overwrite with a bad value found before the dynamics: the same.
  const auto d = run_jampack("run " + (tmp / "plain.toml") + " -o " + (tmp / "A") +
                             " --threads 1 --overwrite --skin 100");
  BOOST_TEST(d.status == 2, d.output);
  BOOST_TEST((run_files(tmp / "A") == before));

  // --overwrite that passes: the whole set replaced; the earlier run's snapshots.h5 is gone (the
  // new case writes none), run.log records what was removed.
  const auto e = run_jampack("run " + (tmp / "plain.toml") + " -o " + (tmp / "A") + " --threads 1 --overwrite --no-check");
  BOOST_REQUIRE_MESSAGE(e.status == 0, e.output);
  const auto after = run_files(tmp / "A");
  BOOST_TEST(!after.count("snapshots.h5"));
  BOOST_TEST(after.size() == 5u);
  BOOST_TEST(contains(after.at("run.log"), "--overwrite: removed the earlier run's thermo.csv"), after.at("run.log"));
  BOOST_TEST(contains(after.at("run.log"), fmt::format("case file: {}", tmp / "plain.toml")));
  BOOST_TEST(after.at("final.data") != before.at("final.data"));  // (another command line in its header)

  // --overwrite and --restart together: a usage error.
  const auto f = run_jampack("run " + (tmp / "plain.toml") + " -o " + (tmp / "A") + " --overwrite --restart " +
                             (tmp / "A/checkpoint.h5"));
  BOOST_TEST(f.status == 64, f.output);
}

BOOST_AUTO_TEST_CASE(a_continuation_refuses_what_does_not_match_its_checkpoint) {
  TempDir tmp("jampack_rundir_continue");
  write_bytes(tmp / "case.toml", small_case(2000000, "[0, 100, 3000000]"));
  // (3e6 is beyond max_steps: refused before anything else)
  const auto bad = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "X") + " --threads 1");
  BOOST_TEST(bad.status == 2, bad.output);
  BOOST_TEST(contains(bad.output, "[output] snapshots: step 3000000 lies beyond every compress or shear stage's length "
                                  "(the largest is 2000000)"), bad.output);
  BOOST_TEST(!fs::exists(tmp / "X/thermo.csv"));

  // The first checkpoint at run step 700 = compress step 200, after the frames at 0 and 100.
  write_bytes(tmp / "case.toml", small_case(2000000, "[0, 100]", 700));
  const auto a = interrupted_run(tmp / "case.toml", tmp / "A", "--no-check");
  BOOST_REQUIRE_MESSAGE(contains(a.output, "status=143"), a.output << read_bytes(tmp / "A.out"));
  const auto before = run_files(tmp / "A");
  const std::string restart = " -o " + (tmp / "A") + " --threads 1 --no-check --restart " + (tmp / "A/checkpoint.h5");
  const auto refused = [&](const std::string& case_file, const std::string& expect) {
    const auto r = run_jampack("run " + case_file + restart);
    BOOST_TEST_CONTEXT(expect) {
      BOOST_TEST(r.status == 2, r.output);
      BOOST_TEST(contains(r.output, expect), r.output);
      BOOST_TEST((run_files(tmp / "A") == before), "a refused continuation changed the directory");
    }
  };

  // Another N.
  std::string text = small_case(2000000, "[0, 100]", 700);
  std::string other_n = text;
  other_n.replace(other_n.find("n = 300"), 7, "n = 400");
  write_bytes(tmp / "other_n.toml", other_n);
  refused(tmp / "other_n.toml", "its run has N = 300 particles, but " + (tmp / "other_n.toml") + " asks for [initial] n = 400");

  // A changed stage parameter: the differing line named.
  std::string other_p = text;
  other_p.replace(other_p.find("pdamp = 12.0"), 12, "pdamp = 13.0");
  write_bytes(tmp / "other_p.toml", other_p);
  refused(tmp / "other_p.toml", "'pdamp = 12.0' in the checkpoint's case, 'pdamp = 13.0' now");

  // thermo.csv cut short before the checkpoint; thermo.csv of another run.
  const std::string thermo = before.at("thermo.csv");
  const std::size_t last_row = thermo.rfind('\n', thermo.size() - 2);
  write_bytes(tmp / "A/thermo.csv", thermo.substr(0, last_row + 1));
  auto cut = before;
  cut["thermo.csv"] = thermo.substr(0, last_row + 1);
  {
    const auto r = run_jampack("run " + (tmp / "case.toml") + restart);
    BOOST_TEST(r.status == 2, r.output);
    BOOST_TEST(contains(r.output, "it is cut short and cannot be continued"), r.output);
    BOOST_TEST((run_files(tmp / "A") == cut));
  }
  std::string foreign = thermo;
  const std::size_t crc = foreign.find("(crc32:");
  BOOST_REQUIRE(crc != std::string::npos);
  foreign.replace(crc + 7, 8, "00000000");
  write_bytes(tmp / "A/thermo.csv", foreign);
  {
    const auto r = run_jampack("run " + (tmp / "case.toml") + restart);
    BOOST_TEST(r.status == 2, r.output);
    BOOST_TEST(contains(r.output, "belongs to another run (its case checksum is crc32:00000000"), r.output);
  }
  write_bytes(tmp / "A/thermo.csv", thermo);

  // snapshots.h5 missing (the run had written frames 0 and 100 by its checkpoint).
  fs::rename(tmp / "A/snapshots.h5", tmp / "snapshots.h5");
  {
    const auto r = run_jampack("run " + (tmp / "case.toml") + restart);
    BOOST_TEST(r.status == 2, r.output);
    BOOST_TEST(contains(r.output, "snapshots.h5: missing; the run that wrote the checkpoint had written 2 frames"),
               r.output);
  }
  fs::rename(tmp / "snapshots.h5", tmp / "A/snapshots.h5");
  BOOST_TEST((run_files(tmp / "A") == before));

  // A complete run: nothing to continue.
  write_bytes(tmp / "short.toml", small_case(700));
  const auto done = run_jampack("run " + (tmp / "short.toml") + " -o " + (tmp / "B") + " --threads 1 --no-check");
  BOOST_REQUIRE_MESSAGE(done.status == 0, done.output);
  const auto r = run_jampack("run " + (tmp / "short.toml") + " -o " + (tmp / "B") + " --threads 1 --no-check --restart " +
                             (tmp / "B/checkpoint.h5"));
  BOOST_TEST(r.status == 2, r.output);
  BOOST_TEST(contains(r.output, "its run is complete (all 2 stages done"), r.output);
}

BOOST_AUTO_TEST_CASE(what_needs_no_dynamics_is_refused_before_the_gate_and_before_any_file) {
  TempDir tmp("jampack_rundir_prechecks");
  struct Bad {
    std::string name, text, args, expect;
  };
  std::string two = small_case();
  two.replace(two.find("n = 300"), 7, "n = 2");
  std::string zero = small_case();
  zero.replace(zero.find("steps = 500"), 11, "steps = 0");
  std::string huge_p = small_case();
  huge_p.replace(huge_p.find("pressure = 1e-5"), 15, "pressure = 1e10");
  std::string relax_only = frictional_scene() + "[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n" +
                           "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 50\n[output]\nsnapshots = [10]\n";
  // Polydispersity 0.9 (the smallest diameter down to 0.1, mass ~1e-3) and density 0.01 (mass
  // 0.0052): the relax stage's F -= gamma v is unstable for dt >= 2 m / gamma.
  std::string poly = small_case();
  poly.replace(poly.find("density = 1.909859317102744"), 27, "density = 1.909859317102744\npolydispersity = 0.9");
  std::string light = small_case();
  light.replace(light.find("density = 1.909859317102744"), 27, "density = 0.01");
  const std::vector<Bad> bad = {
      {"n2", two, "", "2 spheres packed by the compress stage fill a box about 1.12 wide (a cube at phi = 0.74), less "
                      "than twice the neighbour-list cutoff 2 R_max + skin = 1.1; use at least 16 spheres"},
      {"skin", small_case(), "--skin 100", "the initial box is "},
      {"overlap", small_case(), "--max-overlap 1e-9", "above the blow-up limit --max-overlap 1e-09; expected a pressure "
                                                      "below"},
      {"pressure", huge_p, "", "a packing at pressure = 10000000000 carries contact overlaps of at least"},
      {"zero", zero, "", "[stage 1 (relax)] steps = 0 is out of range; expected a number of steps >= 1"},
      {"relax_only", relax_only, "", "[output] snapshots: frames are written at steps of compress and shear "
                                     "stages, and this case has none"},
      {"poly", poly, "", "[stage 1 (relax)] gamma = 1 with [run] dt = 0.03 is unstable for the lightest sphere"},
      {"light", light, "", "the viscous step needs dt < 2 m / gamma = 0.0104"},
  };
  for (const Bad& b : bad) {
    BOOST_TEST_CONTEXT(b.name) {
      write_bytes(tmp / (b.name + ".toml"), b.text);
      const std::string dir = tmp / ("D_" + b.name);
      const auto r = run_jampack("run " + (tmp / (b.name + ".toml")) + " -o " + dir + " --threads 1 " + b.args);
      BOOST_TEST(r.status == 2, r.output);
      BOOST_TEST(contains(r.output, b.expect), r.output);
      BOOST_TEST(!contains(r.output, "contact-kernel check"), r.output);  // before the gate
      BOOST_TEST(run_files(dir).empty());
    }
  }
  // A directory named checkpoint.h5 where the checkpoint goes: found before anything runs.
  fs::create_directories(tmp / "E/checkpoint.h5");
  write_bytes(tmp / "ok.toml", small_case());
  const auto r = run_jampack("run " + (tmp / "ok.toml") + " -o " + (tmp / "E") + " --threads 1");
  BOOST_TEST(r.status == 6, r.output);
  BOOST_TEST(contains(r.output, "checkpoint.h5: is a directory, expected a file path"), r.output);
  BOOST_TEST(!contains(r.output, "contact-kernel check"), r.output);
}

BOOST_AUTO_TEST_CASE(snapshot_step_0_is_the_state_entering_the_compress_stage) {
  TempDir tmp("jampack_rundir_step0");
  write_bytes(tmp / "case.toml", small_case(700, "[0, 400]"));
  const auto a = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "A") + " --threads 1 --no-check");
  BOOST_REQUIRE_MESSAGE(a.status == 0, a.output);
  io::ReadOptions first;
  first.frame = 0;
  const Snapshot f0 = io::read_snapshot(tmp / "A/snapshots.h5", first);
  BOOST_TEST(f0.frames_in_file == 2u);
  BOOST_TEST(f0.step == 500);  // after the 500 relax steps, before any compress step
  // The relax stage zeroed the velocities: the state entering the compress stage is at rest.
  for (double v : f0.particles.velocity) BOOST_TEST(v == 0.0);
}

BOOST_AUTO_TEST_CASE(an_interrupt_during_the_gate_says_no_checkpoint_exists) {
  TempDir tmp("jampack_rundir_gate_signal");
  write_bytes(tmp / "case.toml", small_case());
  // The gate runs ~1 s or more (two 1000-step lockstep runs of 300 spheres on both kernels); the
  // interrupt comes once the lock file exists, i.e. during the checks before any step.
  const auto r = run_shell(fmt::format(
      "{} run {} -o {} --threads 1 > {} 2>&1 & pid=$!; "
      "while [ ! -f {}/.jampack.lock ] && kill -0 $pid 2>/dev/null; do sleep 0.01; done; sleep 0.3; "
      "kill -INT $pid; wait $pid; echo \"status=$?\"",
      JAMPACK_BINARY, tmp / "case.toml", tmp / "A", tmp / "out.txt", tmp / "A"));
  BOOST_TEST(contains(r.output, "status=130"), r.output);
  const std::string out = read_bytes(tmp / "out.txt");
  BOOST_TEST(contains(out, "interrupted during the contact-kernel check, before the run began: no checkpoint exists "
                           "yet and -o " + (tmp / "A") + " is as it was"), out);
  BOOST_TEST(run_files(tmp / "A").empty());
}

// [output] stage_end_snapshots = true: a frame at the last step of every stage too, relax included
// (the state right after overlap removal); it stands for the next compress stage's step 0.
BOOST_AUTO_TEST_CASE(stage_end_snapshots_add_a_frame_at_the_end_of_every_stage) {
  TempDir tmp("jampack_rundir_stage_end");
  std::string text = small_case(700, "[0, 400]");
  text += "stage_end_snapshots = true\n";
  write_bytes(tmp / "case.toml", text);
  const auto a = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "A") + " --threads 1 --no-check");
  BOOST_REQUIRE_MESSAGE(a.status == 0, a.output);
  const std::int64_t steps[] = {500, 900, 1200};  // relax end (= compress step 0), compress 400, compress end 700
  for (long k = 0; k < 3; ++k) {
    io::ReadOptions o;
    o.frame = k;
    const Snapshot f = io::read_snapshot(tmp / "A/snapshots.h5", o);
    BOOST_TEST(f.frames_in_file == 3u);
    BOOST_TEST(f.step == steps[k]);
  }
  // The relax stage's end frame is taken before its velocities are zeroed.
  io::ReadOptions first;
  first.frame = 0;
  double speed = 0;
  for (double v : io::read_snapshot(tmp / "A/snapshots.h5", first).particles.velocity) speed += v * v;
  BOOST_TEST(speed > 0);
  // A relax-only case may ask for stage-end frames (but not for step snapshots).
  write_bytes(tmp / "relax.toml", frictional_scene() + "[initial]\nkind = \"random\"\nn = 300\nphi0 = 0.05\n" +
                                      "[[stage]]\nkind = \"relax\"\ngamma = 1.0\nsteps = 50\n[output]\n"
                                      "stage_end_snapshots = true\n");
  const auto b = run_jampack("run " + (tmp / "relax.toml") + " -o " + (tmp / "B") + " --threads 1 --no-check");
  BOOST_REQUIRE_MESSAGE(b.status == 0, b.output);
  BOOST_TEST(io::read_snapshot(tmp / "B/snapshots.h5").step == 50);
}
