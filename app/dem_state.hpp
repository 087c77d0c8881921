// What `jampack forces` and `jampack nve` share: a scene applied to a configuration read from a
// file (radii, velocities, spins defaulted where the file has none; masses; the time-step limit
// for the file's smallest sphere), and the contact kernel chosen on the command line.
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "compare/contacts_compare.hpp"
#include "core/contact_forces.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"
#include "core/protocol.hpp"
#include "sim/run.hpp"
#include "sim/scene_forces.hpp"

namespace jampack::app {

// The command-line options of the contact kernel that `jampack nve` and `jampack run` share.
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

struct DemState {
  Scene scene;
  Snapshot snapshot;
  std::vector<double> mass;
};

// Reads both files; throws InputError naming the case file's [run] dt if it exceeds the stability
// limit of the smallest sphere in the configuration (pair and, with walls, wall modes), or naming
// the input if a sphere's centre is not strictly between the walls. With walls the snapshot is
// marked periodic in x and y only. A state that carries springs (written by `jampack nve`) must
// have been written under the same scene (Snapshot::scene_parameters), else InputError naming the
// first parameter that differs.
DemState load_dem_state(const std::string& input, long frame, const std::string& case_file);

// Refuses forces that are not finite before they are used or written: two centres at the same
// point (the contact normal r_ij / |r_ij| is 0/0) are an InputError naming both ids and `input`;
// any other non-finite force, torque or virial a NumericalError naming the particle.
void check_forces_finite(const Snapshot& s, const ContactForces& f, const std::string& input);

// The first state of a `jampack run` protocol: the random start ([initial] kind = "random") or
// the configuration file (read as load_dem_state does), with masses; marked triclinic when a
// stage uses a tri barostat, and with the scene's parameters. `description` receives one line for
// run.log; `input` the configuration file read (empty for a random start).
sim::RunState make_initial_state(const Protocol& protocol, const std::string& case_file,
                                 std::string& description, std::string& input);


// Stress of a DEM state as LAMMPS `compute pressure` with `temp/sphere`: (K + W) / V with
// K_ab = sum m v_a v_b + I w_a w_b (I = 2/5 m R^2) and W the pair virial.
Eigen::Matrix3d pressure_tensor(const Snapshot& s, const std::vector<double>& mass,
                                const Eigen::Matrix3d& virial);

}  // namespace jampack::app
