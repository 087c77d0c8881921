// jampack run CASE.toml -o DIR: parses the options and runs sim::run_case (sim/case_run.hpp) with the
// gate and audit of compare/case_run_checks.hpp. The outputs of DIR:
//   thermo.csv   one row every [output] thermo_every steps and at the end of every stage
//                (appended as the run goes, so a long run can be followed; # provenance first)
//   final.h5     the final state with its springs (H5MD; `jampack nve` continues it)
//   final.data   the same as a LAMMPS data file (triclinic header when a stage used tri)
//   snapshots.h5 one H5MD frame per [output] snapshots step of a compress or shear stage (ids in
//                order; observables stage and stage_step per frame; a restart drops the frames
//                written after its checkpoint)
//   checkpoint.h5  everything a continued run needs (sim/checkpoint.hpp): every
//                [output] checkpoint_every_steps steps and checkpoint_every_minutes, at the end,
//                and when SIGINT/SIGTERM/SIGHUP asks the run to stop (it then ends by that signal,
//                exit status 128 + n); --restart DIR/checkpoint.h5 continues bit for bit
//   run.log      the case file, version, host, threads, the gate, why each stage stopped, wall time
#include <fmt/format.h>
#include <limits>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/kernel_options.hpp"
#include "compare/case_run_checks.hpp"
#include "core/io/output_files.hpp"
#include "sim/case_run.hpp"

namespace jampack::app {
namespace {

struct RunArgs {
  std::string case_file, output_dir, restart;
  KernelOptions k;
  long audit_contacts = 0;
  bool overwrite = false;
};

void run_protocol_command(const RunArgs& a, const Provenance& prov) {
  sim::CaseRunOptions o;
  o.case_file = a.case_file;
  o.output_dir = a.output_dir;
  o.restart = a.restart;
  o.kernel = a.k.kernel;
  o.threads = a.k.threads;
  o.skin = a.k.skin;
  o.max_overlap = a.k.max_overlap;
  o.check = !a.k.no_check;
  o.overwrite = a.overwrite;
  o.audit_contacts = a.audit_contacts;
  const sim::CaseRunResult r = sim::run_case(o, compare::case_run_checks(a.k.check_tolerances), prov);
  if (!r.completed) io::end_by_signal(r.signal);
  fmt::print("jampack run: N={} stages={} steps={} phi={:.6f} Z={:.4f} P={:.6g} wall={:.2f} s\n",
             r.particles, r.stages, r.steps, r.phi, r.z, r.pressure, r.seconds);
}

}  // namespace

void add_run_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* c = app.add_subcommand(
      "run",
      "Makes a packing: the initial state and the stages of a case file (relax: viscous overlap\n"
      "removal at constant volume; compress: LAMMPS fix nph/sphere or press/berendsen to a\n"
      "target pressure until the kinetic energy and the stress deviation are below tolerance;\n"
      "shear: LAMMPS fix deform of one tilt at a constant rate, at constant volume or normal stress).\n"
      "Writes DIR/thermo.csv, final.h5, final.data, run.log, checkpoint.h5 (continue with\n"
      "--restart; SIGINT/SIGTERM write it and exit 128 + signal) and snapshots.h5 ([output]\n"
      "snapshots). Before the fast kernel is used it is checked against the reference on 300\n"
      "spheres of the same scene (skip with --no-check; a failed check exits 5).");
  c->add_option("case", args->case_file, "case file (TOML) with [initial] and [[stage]] tables")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("-o,--output", args->output_dir, "output directory (created if missing)")->required();
  add_kernel_options(c, args->k, "stop a compress stage if an overlap exceeds this fraction of the smaller radius");
  c->add_option("--audit-contacts", args->audit_contacts,
                "every N steps, recount the touching pairs of the whole packing over all pairs (O(N^2)) and stop with\n"
                "exit 5 if the kernel's count differs (an audit of the neighbour list; default 0: off)")
      ->check(integer_in(0, std::numeric_limits<int>::max()));
  CLI::Option* overwrite = c->add_flag("--overwrite", args->overwrite,
              "replace an earlier run in -o DIR (its files are removed once this run has passed its checks;\n"
              "without it a fresh run into a directory holding a run is refused)");
  c->add_option("--restart", args->restart,
                "continue the run of -o DIR from its checkpoint (DIR/checkpoint.h5), bit for bit")
      ->check(CLI::ExistingFile)
      ->excludes(overwrite);
  c->callback([args, provenance] { run_protocol_command(*args, provenance); });
}

}  // namespace jampack::app
