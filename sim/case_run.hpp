// A run of a case file as a library object: the protocol (core/protocol.hpp) from its initial
// state (sim/dem_state.hpp) or from a checkpoint, through its stages (sim/stages.hpp), into a run
// directory (sim/run_files.hpp and core/io/run_directory.hpp):
//   thermo.csv, snapshots.h5, run.log   as the run goes (sim/run_files.hpp)
//   final.h5     the final state with its springs (H5MD; `jampack nve` continues it)
//   final.data   the same as a LAMMPS data file (triclinic header when a stage used tri)
//   checkpoint.h5  everything a continued run needs (sim/checkpoint.hpp): at the cadence of
//                [output], at the end, and when SIGINT/SIGTERM/SIGHUP asks the run to stop;
//                restart from it continues bit for bit
// Before the fast kernel touches the packing the gate runs on a sample of the scene; sim/ does not
// include compare/, so the gate and the contact audit are handed in (compare/case_run_checks.hpp
// makes them). `jampack run` and the Python module's jampack.run are the two callers.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "core/protocol.hpp"
#include "core/provenance.hpp"
#include "sim/run_files.hpp"
#include "sim/scene_forces.hpp"

namespace jampack::sim {

struct CaseRunOptions {
  std::string case_file, output_dir;
  std::string restart;           // a checkpoint.h5 to continue from (empty: a fresh run)
  std::string kernel = "fast";   // "fast" or "reference"
  int threads = 0;               // 0: all
  double skin = 0;               // neighbour-list skin (length); 0: 0.1 diameter
  double max_overlap = 0.5;      // a compress stage stops if an overlap exceeds this of the smaller radius
  bool check = true;             // run the gate before the fast kernel is used
  bool overwrite = false;        // replace an earlier run in output_dir
  long audit_contacts = 0;       // recount all pairs every N steps of a stage (0: off)
  // How messages name the output directory and the restart file (the CLI's options, or Python's
  // arguments).
  std::string output_name = "-o", restart_name = "--restart", overwrite_name = "--overwrite";
};

// The gate and the audit (compare/case_run_checks.hpp).
struct CaseRunChecks {
  // Checks the fast kernel against the reference on a sample of the scene (and of its first shear
  // stage, if any); returns run.log's line; throws CheckFailed.
  std::function<std::string(const SceneLaw& law, const Protocol& protocol, int threads)> gate;
  CountTouching count_touching;  // for audit_contacts
};

struct CaseRunResult {
  bool completed = false;  // false: stopped by `signal`, checkpoint written (continue with restart)
  int signal = 0;
  std::size_t particles = 0;
  std::size_t stages = 0;
  std::int64_t steps = 0;  // in this call
  double phi = 0, z = 0, pressure = 0, seconds = 0;
  std::string checkpoint;  // the checkpoint's path
};

// Runs the case into its directory (see above). `prov` is the caller's provenance (command line).
// Deferred signals are installed for the run (io::install_deferred_signals); the caller decides
// how a run stopped by one ends (the CLI by the signal, Python by KeyboardInterrupt).
CaseRunResult run_case(const CaseRunOptions& options, const CaseRunChecks& checks, Provenance prov);

}  // namespace jampack::sim
