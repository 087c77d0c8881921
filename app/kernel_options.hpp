// The command-line options of the contact kernel that `jampack nve`, `run` and `compare contacts` share.
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "compare/contacts_compare.hpp"

namespace jampack::app {

struct KernelOptions {
  std::string kernel = "fast";
  double skin = 0, max_overlap = 0.5;
  int threads = 0;
  bool no_check = false;
  // The gate's pass criteria (--check-force-tolerance, --check-trajectory-tolerance): an auditor
  // may want them tighter than the defaults, whose reasons compare/contacts_compare.hpp gives.
  compare::ContactTolerances check_tolerances;
};
// Registers --kernel, --threads, --skin, --max-overlap (with `max_overlap_help`), --no-check and
// the gate's two tolerances.
void add_kernel_options(CLI::App* command, KernelOptions& options, const std::string& max_overlap_help);
// Registers --check-force-tolerance and --check-trajectory-tolerance (also `jampack compare contacts`).
void add_check_tolerance_options(CLI::App* command, compare::ContactTolerances& tolerances);

}  // namespace jampack::app
