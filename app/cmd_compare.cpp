// jampack compare sq: the gate between the reference (direct sum) and fast (NUFFT) S(q).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <cstdint>
#include <limits>
#include <memory>
#include <sstream>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/kernel_options.hpp"
#include "app/exit_codes.hpp"
#include "app/output.hpp"
#include "compare/contact_suite.hpp"
#include "compare/contacts_compare.hpp"
#include "compare/coord_compare.hpp"
#include "compare/error_sweep.hpp"
#include "core/binning.hpp"
#include "core/contact_params.hpp"
#include "compare/sq_compare.hpp"
#include "compare/sq_suite.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"

namespace jampack::app {
namespace {

struct CompareSqArgs {
  std::string input, sweep, plot, sizes = "1e4,1e5,1e6";
  std::vector<double> tols{1e-3, 1e-6, 1e-9};
  double q_max = 0, upsampling = 0;  // 0: automatic, as jampack sq
  std::size_t subset = 0;
  long frame = -1;
  int repeats = 3;
};

std::vector<std::size_t> parse_sizes(const std::string& s) {
  std::vector<std::size_t> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    try {
      const double v = std::stod(tok);
      if (!(v >= 1)) throw std::invalid_argument("");
      out.push_back(static_cast<std::size_t>(std::llround(v)));
    } catch (const std::logic_error&) {
      throw UsageError(fmt::format("--sizes '{}': expected comma-separated particle counts", s));
    }
  }
  return out;
}

void run_gate(const CompareSqArgs& a) {
  std::vector<compare::SqCase> cases;
  if (a.input.empty()) {
    cases = compare::standard_sq_cases();
  } else {
    io::ReadOptions ro;
    ro.frame = a.frame;
    const Snapshot s = io::read_snapshot(a.input, ro);
    const double q_max = a.q_max > 0 ? a.q_max : default_q_max(s.box, s.particles.size(), 3);
    cases.push_back({a.input, fractional_points(s.box, s.particles),
                     half_space_vectors(s.box, q_max)});
  }
  int failures = 0;
  for (const auto& c : cases)
    for (const double tol : a.tols) {
      fast::SqOptions o;
      o.tol = tol;
      o.upsampling = a.upsampling;
      const auto r = compare::compare_sq(
          c.name, c.points, c.set, o,
          a.subset > 0 ? std::optional<std::size_t>(a.subset) : std::nullopt);
      fmt::print("{}\n", compare::format_comparison(r));
      failures += !r.passed();
    }
  if (failures)
    throw CheckFailed(fmt::format("{} comparison(s) exceeded their tolerance", failures));
  fmt::print("all comparisons within tolerance: max |S_fast - S_reference| <= tol\n");
}

void run_sweep(const CompareSqArgs& a) {
  io::check_output_location(a.sweep, "--sweep");
  if (!a.plot.empty()) io::check_output_location(a.plot, "--plot");
  compare::SweepOptions o;
  o.sizes = parse_sizes(a.sizes);
  if (a.q_max > 0) o.q_max = a.q_max;
  if (a.subset > 0) o.subset = a.subset;
  o.repeats = a.repeats;
  std::vector<std::string> notes;
  const auto rows = compare::run_error_sweep(o, &notes);
  std::string csv = fmt::format("# jampack compare sq --sweep, q_max = {}, uniform random points at "
                                "rho = 1.2; t_fast median of {} runs; upsampling 0 = automatic "
                                "(sigma: the factor it chose)\n",
                                o.q_max, o.repeats);
  for (const auto& n : notes) csv += "# skipped: " + n + "\n";
  csv += compare::sweep_csv_header();
  for (const auto& r : rows) {
    csv += compare::sweep_csv_row(r);
    fmt::print("N={:<8} up={:<4} sigma={:<4} tol={:<7.0e} w={:<2} max|dS|={:<9.3g} rms={:<9.3g} t_fast={:.4f}s "
               "t_ref(all vectors)={:.3g}s speedup={:.3g}\n",
               r.n, r.upsampling > 0 ? fmt::format("{}", r.upsampling) : "auto", r.sigma, r.tol, r.width, r.max_error, r.rms_error, r.t_fast, r.t_ref_all,
               r.t_ref_all / r.t_fast);
  }
  write_text_file_atomically(a.sweep, csv);
  if (!a.plot.empty()) {
    const std::string cmd = fmt::format("/usr/bin/python3 '{}/plot_error_vs_time.py' '{}' -o '{}'",
                                        JAMPACK_TOOLS_DIR, a.sweep, a.plot);
    if (std::system(cmd.c_str()) != 0)
      throw OutputError(fmt::format("--plot {}: plotting failed (command: {})", a.plot, cmd));
  }
}

struct CompareContactsArgs {
  std::string case_file, dt_sweep;
  long steps = 1000;
  int threads = 0;
  compare::ContactTolerances tolerances;  // --check-force-tolerance, --check-trajectory-tolerance
};

// The contact gate: every feature set on two dense random configurations (one evaluation), a hot
// flow for `steps` steps, and a 10^4-step damped relaxation with all friction slots; or, with
// --case, the library check on a sample of that scene.
void run_dt_sweep(const CompareContactsArgs& a) {
  io::check_output_location(a.dt_sweep, "--dt-sweep");
  const InteractionParams law = a.case_file.empty() ? compare::standard_laws().back().law
                                                    : read_scene(a.case_file).interaction;
  const std::vector<double> factors{10, 20, 40, 80, 160};
  const double total_time = 30;
  const auto rows = compare::dt_error_sweep(law, total_time, factors, 400, a.threads);
  std::string csv = fmt::format(
      "# jampack compare contacts --dt-sweep: 400 dense spheres relaxing (phi 0.70), time {}, "
      "fast kernel; error against dt = t_c/{}/16\n# law: {}\n",
      total_time, factors.back(), a.case_file.empty() ? compare::standard_laws().back().name : a.case_file);
  csv += "dt,dt_over_tc,steps,max_position_error_diameters,max_velocity_error,seconds\n";
  for (const auto& r : rows) {
    csv += fmt::format("{:.6g},{:.6g},{},{:.6g},{:.6g},{:.6g}\n", r.dt, r.dt_over_tc, r.steps,
                       r.position_error, r.velocity_error, r.seconds);
    fmt::print("dt = t_c/{:<5g} {:>7} steps  |dx| {:9.3g} diameters  |dv| {:9.3g}  {:.3f} s\n",
               1 / r.dt_over_tc, r.steps, r.position_error, r.velocity_error, r.seconds);
  }
  write_text_file_atomically(a.dt_sweep, csv);
}

void run_contacts_gate(const CompareContactsArgs& a) {
  if (!a.dt_sweep.empty()) return run_dt_sweep(a);
  if (!a.case_file.empty()) {
    const Scene scene = read_scene(a.case_file);
    const auto k = compare::check_contact_kernel(sim::SceneLaw(scene), scene.particles, scene.dt, compare::gate_spheres,
                                                 a.steps, a.threads, false, a.tolerances);
    fmt::print("{}: 300 spheres, contacts {} (same set), |dF| {:.2g} |dT| {:.2g} |dW| {:.2g}; "
               "{} steps: |dx| {:.2g} |dv| {:.2g} |dw| {:.2g}; time ref {:.3f} s, fast {:.3f} s\n",
               a.case_file, k.forces.contacts_reference, k.forces.force_error, k.forces.torque_error,
               k.forces.virial_error, a.steps, k.trajectory.position_error,
               k.trajectory.velocity_error, k.trajectory.omega_error, k.trajectory.seconds_reference,
               k.trajectory.seconds_fast);
    fmt::print("the fast contact kernel agrees with the reference on this scene (tolerances: force {:.3g}, "
               "trajectory {:.3g})\n", a.tolerances.force, a.tolerances.trajectory);
    return;
  }
  using Part = compare::ContactSuiteRow::Part;
  const compare::ContactTolerances& tol = a.tolerances;
  int section = -1;
  const int failures = compare::run_contact_suite(a.threads, a.steps, tol, [&](const compare::ContactSuiteRow& row) {
    const char* verdict = row.passed ? "ok" : "FAILED";
    const compare::ContactComparison& c = row.forces;
    const char* sets = c.same_contact_set ? "same set" : "DIFFERENT SETS";
    if (static_cast<int>(row.part) != section) {
      section = static_cast<int>(row.part);
      if (row.part == Part::forces)
        fmt::print("one evaluation from zero springs (tolerance {:.3g} of the largest value):\n", tol.force);
      else if (row.part == Part::wall_forces)
        fmt::print("the same between a floor and a ceiling, frictional walls, gravity ({}):\n",
                   compare::contact_suite_wall_sample);
      else
        fmt::print("trajectories (positions / diameter, velocities and spins / their largest value; "
                   "tolerance {:.3g}):\n", tol.trajectory);
    }
    if (row.part == Part::forces)
      fmt::print("  {:<38} {:<38} contacts {:>4} {} |dF| {:8.2g} |dT| {:8.2g} |dW| {:8.2g}  ref "
                 "{:.2e} s fast {:.2e} s  {}\n",
                 row.name, row.configuration, c.contacts_reference, sets, c.force_error, c.torque_error,
                 c.virial_error, c.seconds_reference, c.seconds_fast, verdict);
    else if (row.part == Part::wall_forces)
      fmt::print("  {:<38} contacts {:>4} wall contacts {:>3} {} |dF| {:8.2g} |dT| {:8.2g} |dW| {:8.2g}  {}\n",
                 row.name, c.contacts_reference, c.wall_contacts_reference, sets, c.force_error, c.torque_error,
                 c.virial_error, verdict);
    else {
      const compare::TrajectoryComparison& t = row.trajectory;
      fmt::print("  {:<58} {:>6} steps {:>4} list builds |dx| {:8.2g} |dv| {:8.2g} |dw| {:8.2g} "
                 "|dxi| {:8.2g}  ref {:.2f} s fast {:.2f} s  {}\n",
                 row.name, row.steps, t.list_builds, t.position_error, t.velocity_error, t.omega_error,
                 t.history_error, t.seconds_reference, t.seconds_fast, verdict);
    }
  });
  if (failures)
    throw CheckFailed(fmt::format("{} contact comparison(s) exceeded their tolerance", failures));
  fmt::print("all contact comparisons within tolerance\n");
}

// jampack compare coord: the window-count suite (compare/coord_compare.hpp), fast and reference
// counts of every particle and radius identical, and the pair-histogram gate on the same inputs.
void run_coord_gate(int threads) {
  std::size_t failures = 0;
  for (const compare::CoordSuiteRow& row : compare::coord_suite(threads)) {
    fmt::print("  {:<44} N = {:>5}, {} radii (up to {:.4g}): {} counts differ  ref {:.3f} s fast {:.3f} s  {}\n", row.name,
               row.particles, row.radii.size(), row.radii.empty() ? 0.0 : *std::max_element(row.radii.begin(), row.radii.end()),
               row.mismatches, row.reference_seconds, row.fast_seconds, row.mismatches == 0 ? "ok" : "FAILED");
    failures += row.mismatches > 0;
  }
  if (failures) throw CheckFailed(fmt::format("{} window-count comparison(s) found differing counts", failures));
  fmt::print("all window counts identical in both kernels\n");
}

}  // namespace

void add_compare_command(CLI::App& app, const Provenance& provenance) {
  CLI::App* cmp = app.add_subcommand(
      "compare", "Run the fast and reference kernels on the same inputs and assert agreement.");
  cmp->require_subcommand(1);
  auto args = std::make_shared<CompareSqArgs>();
  CLI::App* sq = cmp->add_subcommand(
      "sq",
      "S(q): fast (NUFFT) against reference (direct sum). Without INPUT, runs the standard small\n"
      "cases (random, maximal tilts, crystal, replicated, re-tilted crystal, 2D slab, folded) at\n"
      "each --tol and fails (exit 5) if any max |S_fast - S_ref| exceeds tol. With --sweep,\n"
      "writes error against run time for tol = 1e-2..1e-12 at the --sizes given.");
  sq->add_option("input", args->input, "compare on this file instead of the standard cases")
      ->check(CLI::ExistingFile);
  sq->add_option("--frame", args->frame, "frame of INPUT")
      ->check(integer_in(std::numeric_limits<long>::min(), std::numeric_limits<long>::max()));
  sq->add_option("--tol", args->tols, "tolerances to check")
      ->default_str("1e-3 1e-6 1e-9")
      ->check(positive_number);
  sq->add_option("--qmax", args->q_max, "largest |q| for INPUT or the sweep")->check(positive_number);
  sq->add_option("--upsampling", args->upsampling,
                 "fine grid / modes for the gate: 0 = automatic (as jampack sq), or e.g. 2, 3, 1.25")
      ->default_val(0.0);
  sq->add_option("--subset", args->subset,
                 "compare on this many vectors only (largest S + fixed-seed random)")
      ->check(integer_in(1, std::numeric_limits<std::int32_t>::max()));
  sq->add_option("--sweep", args->sweep, "write the error-vs-run-time table (CSV) here");
  sq->add_option("--sizes", args->sizes, "sweep sizes, comma separated")->default_val("1e4,1e5,1e6");
  sq->add_option("--repeats", args->repeats, "sweep: fast timing is the median of this many runs")
      ->default_val(3)
      ->check(integer_in(1, 1000));
  sq->add_option("--plot", args->plot, "sweep: plot error against run time (PNG)");
  sq->callback([args] {
    if (args->sweep.empty())
      run_gate(*args);
    else
      run_sweep(*args);
  });
  auto cargs = std::make_shared<CompareContactsArgs>();
  CLI::App* contacts = cmp->add_subcommand(
      "contacts",
      "Contact forces: fast (cell + Verlet list) against reference (all pairs). Without --case,\n"
      "every feature set on dense random overlapping spheres (phi 0.55 and 0.70, large tilts,\n"
      "polydisperse, particles across the boundaries): contact sets identical, forces, torques,\n"
      "virial within 1e-12; trajectories within 1e-9 (both options); the same for a bed between flat walls\n"
      "under gravity. With --case, the check that `jampack nve`\n"
      "runs on a 300-sphere sample of that scene. Exit 5 if anything disagrees.");
  contacts->add_option("--case", cargs->case_file, "check this scene only")->check(CLI::ExistingFile);
  contacts->add_option("--dt-sweep", cargs->dt_sweep,
                       "write time-step error against run time (CSV) here instead of the gate");
  contacts->add_option("--steps", cargs->steps, "steps of the hot-flow trajectories")
      ->default_val(1000)
      ->check(integer_in(1, 1'000'000'000));
  contacts->add_option("--threads", cargs->threads, "threads of the fast kernel (default: all)")
      ->check(integer_in(1, max_threads));
  add_check_tolerance_options(contacts, cargs->tolerances);
  contacts->callback([cargs] { run_contacts_gate(*cargs); });
  auto coord_threads = std::make_shared<int>(0);
  CLI::App* coord = cmp->add_subcommand(
      "coord",
      "Window counts: fast (cell rows, bulk prefix sums) against reference (all pairs) on random\n"
      "centres in a cube and in the most tilted box, simple-cubic and FCC crystals with sites on cell\n"
      "faces and shells on the window surface, and a re-tilted crystal: every count identical, or\n"
      "exit 5.");
  coord->add_option("--threads", *coord_threads, "threads of both kernels (default: all)")->check(integer_in(1, max_threads));
  coord->callback([coord_threads] { run_coord_gate(*coord_threads); });
}

}  // namespace jampack::app
