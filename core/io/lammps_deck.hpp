// A LAMMPS input deck that runs a `jampack run` protocol (core/protocol.hpp) with the Debian
// `lmp` (2022-01-06) or any later LAMMPS, for runs at cluster scale: the same contact law
// (pair_style granular), the same stages (fix nve/sphere + fix viscous; fix nph/sphere or fix
// press/berendsen), the same stop rule (fix halt on translational KE per particle and the
// stress deviation from compute pressure with temp/sphere over the components the barostat
// controls: sim/kinetic.hpp), the same step counters
// (reset_timestep 0 at every stage) and write_data of the final state. The initial state is read
// from a data file written beside it (jampack export lammps writes both), or, for a random start
// of any size (10^8 spheres are an 8 GB data file), placed by LAMMPS itself (create_atoms).
#pragma once
#include <string>

#include "core/protocol.hpp"

namespace jampack::io {

// The `pair_coeff * *` arguments of the granular law, e.g. "hooke 1 0.5 tangential linear_history
// 0.2857142857142857 0.5 0.3 damping mass_velocity". Numbers in their shortest exact form.
// Throws InputError for a law the 2022 pair_style granular cannot express.
std::string granular_pair_coeff(const InteractionParams& law);

struct DeckOptions {
  std::string data_file = "initial.data";   // read_data argument
  std::string final_data = "final.data";    // write_data argument
  double skin = 0.1;                        // neighbor skin (length)
  // LAMMPS places the random start itself instead of reading data_file ([initial] kind =
  // "random" only): region (prism if a stage uses tri) of edge L = (N pi d^3 (1 + p^2) / (6 phi0))^(1/3)
  // (p the polydispersity: <d^3> of the uniform diameters), create_atoms random N with seed
  // 1 + seed mod 899999999 (RanPark's range), diameters d (1 + p (2 u - 1)) from an atom-style
  // random() (per rank: they depend on the rank count), density, zero velocities. The same
  // distribution as jampack's random start, not the same centres.
  bool create_atoms = false;
};

// The whole deck as text; its header comment names the case file and jampack's version. A pour
// protocol gets lammps_pour_deck's.
std::string lammps_deck(const Protocol& protocol, const std::string& case_name,
                        const DeckOptions& options, const std::string& version);

// The deck of a pour protocol (core/io/lammps_pour_deck.cpp): the same scene and insertion rule with
// fix pour batches in LAMMPS's random numbers; no initial data file.
std::string lammps_pour_deck(const Protocol& protocol, const std::string& case_name,
                             const DeckOptions& options, const std::string& version);

}  // namespace jampack::io
