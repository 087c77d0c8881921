// jampack: jammed packings of frictional spheres -- structure analysis and file conversion.
#include <cstdio>
#include <exception>
#include <fmt/format.h>
#include <string>

#include "app/commands.hpp"
#include "app/exit_codes.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"

int main(int argc, char** argv) {
  using namespace jampack;
  const Provenance provenance = Provenance::from_command_line(argc, argv);
  CLI::App app{
      "jampack " JAMPACK_VERSION " -- jammed packings of frictional spheres.\n\n"
      "Reads LAMMPS dumps and data files, H5MD and extended XYZ; computes the static structure\n"
      "factor S(q) on the reciprocal lattice of the (triclinic, periodic) box, with a direct-sum\n"
      "reference and a non-uniform FFT that honours a stated absolute error; and runs the\n"
      "granular contact law of LAMMPS pair_style granular (Hooke, sliding, rolling, twisting),\n"
      "with flat z walls (fix wall/gran) and gravity, by an all-pairs reference and a\n"
      "cell/Verlet-list kernel checked against it (nve, forces, compare contacts).\n"
      "Lengths, times and forces are in the input's units; wavenumbers q in inverse input length.",
      "jampack"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "jampack " JAMPACK_VERSION);
  app::add_sq_command(app, provenance);
  app::add_convert_command(app, provenance);
  app::add_compare_command(app, provenance);
  app::add_forces_command(app, provenance);
  app::add_nve_command(app, provenance);
  app::add_run_command(app, provenance);
  app::add_export_command(app, provenance);
  app::add_coord_command(app, provenance);
  app::add_rdf_command(app, provenance);
  app::add_fit_command(app, provenance);
  app::add_prepeak_command(app, provenance);
  app::add_report_command(app, provenance);
  io::install_signal_cleanup();
  const auto fail = [](const char* kind, const char* what, int status) {
    std::fprintf(stderr, "jampack: %s: %s\n", kind, what);
    return status;
  };
  // An unknown subcommand is named as such (CLI11 would call it an unexpected argument).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "jampack: usage error: unknown subcommand '%s'; expected one of %s (see jampack --help)\n",
                   argv[1], names.c_str());
      return app::exit_usage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with status 0; every real parse error is a usage error.
    const int status = app.exit(e);
    return status == 0 ? app::exit_ok : app::exit_usage;
  } catch (const app::UsageError& e) {
    return fail("usage error", e.what(), app::exit_usage);
  } catch (const ParameterError& e) {  // an analysis parameter given on the command line
    return fail("usage error", e.what(), app::exit_usage);
  } catch (const InputError& e) {
    return fail("input error", e.what(), app::exit_input_error);
  } catch (const NumericalError& e) {
    return fail("numerical error", e.what(), app::exit_numerical_error);
  } catch (const ResourceError& e) {
    return fail("not enough resources", e.what(), app::exit_resource_error);
  } catch (const CheckFailed& e) {
    return fail("check failed", e.what(), app::exit_check_failed);
  } catch (const OutputError& e) {
    return fail("output error", e.what(), app::exit_output_error);
  } catch (const std::bad_alloc&) {
    return fail("not enough resources", "out of memory (std::bad_alloc); please report the "
                "command, which should have refused this before allocating", app::exit_resource_error);
  } catch (const std::exception& e) {
    return fail("internal error", e.what(), app::exit_internal_error);
  }
  return app::exit_ok;
}
