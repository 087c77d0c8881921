// K velocity-Verlet steps (LAMMPS fix nve/sphere) of a DEM state, on the same stepper as every
// protocol stage (sim::Run without stage hooks): LAMMPS's setup (forces of the current state,
// springs not advanced) unless the state carries the forces and springs `jampack nve` wrote, so
// that a continued run equals an uninterrupted one bit for bit; the blow-up check after every step;
// the final state in id order with its springs stored, time advanced. `jampack nve` is its caller.
#pragma once
#include <string>

#include "sim/dem_state.hpp"

namespace jampack::sim {

struct NveOptions {
  long steps = 0;
  std::string kernel = "fast";  // "fast" or "reference"
  int threads = 0;              // 0: all
  double skin = 0;              // 0: 0.1 diameter
  double max_overlap = 0.5;     // stop (NumericalError) if an overlap exceeds this of the smaller radius
  std::string max_overlap_name = "--max-overlap";  // how messages name it
  std::string input;            // the state's source, for messages
};

struct NveResult {
  double seconds = 0;            // the steps' wall time
  std::string kernel;            // the kernel's description
  Eigen::Matrix3d pressure = Eigen::Matrix3d::Zero();  // (K + W) / V of the final state
};

// Advances `state` (its snapshot, masses and forces) in place; state.snapshot ends in id order.
NveResult run_nve(RunState& state, const Scene& scene, const NveOptions& options);

}  // namespace jampack::sim
