// Subcommands of the jampack executable. Each add_* registers its options on `app` and sets a
// callback; `provenance` carries the command line into every file written.
#pragma once
#include <CLI/CLI.hpp>

#include "core/provenance.hpp"

namespace jampack::app {

void add_sq_command(CLI::App& app, const Provenance& provenance);
void add_convert_command(CLI::App& app, const Provenance& provenance);
void add_compare_command(CLI::App& app, const Provenance& provenance);
void add_forces_command(CLI::App& app, const Provenance& provenance);
void add_nve_command(CLI::App& app, const Provenance& provenance);
void add_run_command(CLI::App& app, const Provenance& provenance);
void add_export_command(CLI::App& app, const Provenance& provenance);
void add_coord_command(CLI::App& app, const Provenance& provenance);
void add_rdf_command(CLI::App& app, const Provenance& provenance);
void add_fit_command(CLI::App& app, const Provenance& provenance);
void add_prepeak_command(CLI::App& app, const Provenance& provenance);
void add_report_command(CLI::App& app, const Provenance& provenance);

}  // namespace jampack::app
