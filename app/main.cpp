// jampack: jammed packings of frictional spheres -- structure analysis and file conversion.
#include <cstdio>
#include <exception>
#include <fmt/format.h>

#include "app/commands.hpp"
#include "app/exit_codes.hpp"
#include "core/errors.hpp"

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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const InputError& e) {
    std::fprintf(stderr, "jampack: input error: %s\n", e.what());
    return app::exit_input_error;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "jampack: numerical error: %s\n", e.what());
    return app::exit_numerical_error;
  } catch (const ResourceError& e) {
    std::fprintf(stderr, "jampack: not enough resources: %s\n", e.what());
    return app::exit_resource_error;
  } catch (const app::CheckFailed& e) {
    std::fprintf(stderr, "jampack: check failed: %s\n", e.what());
    return app::exit_check_failed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jampack: error: %s\n", e.what());
    return app::exit_internal_error;
  }
  return 0;
}
