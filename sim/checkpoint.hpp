// What a `jampack run` checkpoint holds beyond the particles, springs and list reference of its
// snapshot (written by io::write_snapshot as H5MD): where the protocol is (stage, its step
// counter and start time), the Nose-Hoover barostat's variables (strain rates, masses, chain,
// dilation centre), the virial and contact numbers of the last force call (the next step's first
// barostat half-step and the stop test read them) and the box of the last list build. Restored
// into a Run before its first step, the run continues bit for bit as if it had not stopped.
#pragma once
#include <string>

#include "core/io/run_directory.hpp"
#include "sim/run.hpp"
#include "sim/stages.hpp"

namespace jampack::sim {

// Fills state.snapshot.run_state and the run's identity (Run::store_springs must have run: springs
// and list reference).
void pack_checkpoint(const ProtocolPosition& position, RunState& state,
                     const std::vector<double>& list_box, const io::RunIdentity& identity);

// The inverse; InputError naming `file` if an entry is missing or has the wrong length, or if the
// checkpoint holds no run identity (written by a jampack before it kept one). Returns the list
// box (empty if none was recorded).
std::vector<double> unpack_checkpoint(const Snapshot& snapshot, const std::string& file,
                                      ProtocolPosition& position, ContactForces& forces,
                                      io::RunIdentity& identity);

}  // namespace jampack::sim
