// A case file as a LAMMPS deck and the state it starts from: what `jampack export lammps` writes.
// The deck (core/io/lammps_deck.hpp) runs the protocol of the case from the state `jampack run`
// starts from (the same random centres for the same seed), or, with create_atoms, from a random
// start of the same distribution that LAMMPS places itself; a pour inserts every sphere in LAMMPS.
// Refused here, before anything is written: what LAMMPS cannot run (fix press/berendsen on a
// triclinic box) and a start the neighbour list cannot hold (sim/run_checks.hpp).
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "core/io/lammps_deck.hpp"
#include "core/io/snapshot_io.hpp"
#include "core/protocol.hpp"

namespace jampack::sim {

struct LammpsExport {
  std::string deck;                  // in.lammps
  std::optional<Snapshot> initial;   // initial.data's state; none when LAMMPS places or pours the spheres
  std::string initial_description;   // how the initial state was made (one line)
  std::string initial_input;         // the configuration file it was read from (empty: a random start)
  std::size_t n = 0;                 // spheres of the start
  bool pour = false;                 // a pour protocol: LAMMPS inserts every sphere (no initial.data)
  std::int64_t poured = 0;           // spheres the pour stages insert
};

// `case_file` names the case in the deck's header and in messages; `version` is jampack's.
LammpsExport export_lammps(const Protocol& protocol, const std::string& case_file, const io::DeckOptions& options,
                           const std::string& version);

}  // namespace jampack::sim
