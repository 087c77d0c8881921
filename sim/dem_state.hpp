// The first state of a run: a scene applied to a configuration read from a file (radii,
// velocities, spins defaulted where the file has none; masses; the time-step limit for the file's
// smallest sphere), or the random start or empty pour box of a protocol. `jampack forces`, `nve`,
// `run`, `export` and the Python module share it.
#pragma once
#include <string>
#include <vector>

#include "core/contact_forces.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"
#include "core/protocol.hpp"
#include "sim/run.hpp"

namespace jampack::sim {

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

// The first state of a `jampack run` protocol: the random start ([initial] kind = "random") or
// the configuration file (read as load_dem_state does), with masses; marked triclinic when a
// stage uses a tri barostat, and with the scene's parameters. `description` receives one line for
// run.log; `input` the configuration file read (empty for a random start).
sim::RunState make_initial_state(const Protocol& protocol, const std::string& case_file,
                                 std::string& description, std::string& input);


// The same from a scene already read (the case file named `case_file` in messages).
DemState load_dem_state(const std::string& input, long frame, const Scene& scene, const std::string& case_file);
// The same on a snapshot already in memory (named `input` in messages).
DemState dem_state_of(Snapshot snapshot, const Scene& scene, const std::string& case_file, const std::string& input);

// The forces of a state under the `kernel` ("fast" or "reference") with the list skin (0: 0.1
// diameter): forces, torques, the pair virial (per particle when `per_particle_virial`), and the
// pressure tensor (K + W) / V. Springs::zero: tangential, rolling and twisting springs at zero
// (LAMMPS's setup, the first contact step: what a data file without springs gives);
// Springs::of_state: the springs the state carries (a run's final.h5 or checkpoint), not advanced
// -- the forces the run had at that step, so a frictional bed at rest balances its weight.
// Non-finite forces are refused (check_forces_finite, naming `input`).
enum class Springs { zero, of_state };
struct StateForces {
  ContactForces forces;
  Eigen::Matrix3d pressure = Eigen::Matrix3d::Zero();
  std::string kernel_description;
};
StateForces forces_of_state(const DemState& state, const std::string& kernel, double skin, int threads,
                            bool per_particle_virial, const std::string& input, Springs springs = Springs::zero);

}  // namespace jampack::sim
