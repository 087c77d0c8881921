// The protocol stages of `jampack run` (core/protocol.hpp) on a Run (sim/run.hpp):
//   relax    constant volume, fix viscous F -= gamma v, a fixed number of steps; optionally
//            v = w = 0 at the end (the paper's deck: "velocity all set 0 0 0", "set omega 0")
//   compress fix nph/sphere (sim/nose_hoover.hpp) or fix press/berendsen with fix nve/sphere,
//            until KE_trans / N < ke_tol and the stress deviation over the components the
//            barostat controls < p_tol (sim/kinetic.hpp; tested at the end of
//            every check_every-th step of the stage, as fix halt), or max_steps; with ke_of =
//            non_rattlers the KE and N are those of the particles with at least
//            rattler_min_contacts contacts at that step (none: not met).
//   shear    fix deform (sim/shear.hpp), with fix nph/sphere on the gradient length for normal =
//            "pressure": its steps (strain / (|rate| dt)), no stop test.
//   pour     insertions onto the floor under gravity (sim/pour.hpp), then until KE_trans / N <
//            settle_ke (every check_every steps) or max_steps.
// Each stage starts as a LAMMPS `run` does: the forces of the current state with the springs
// not advanced (setup), the step counter of the stage at 0 (reset_timestep); the time runs on.
// Rows of thermodynamic output, snapshots and the end of each stage go to a RunObserver, so this
// layer writes no files.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/errors.hpp"
#include "core/protocol.hpp"
#include "sim/nose_hoover.hpp"
#include "sim/pour.hpp"
#include "sim/shear.hpp"
#include "sim/run.hpp"

namespace jampack::sim {

// Where a protocol run is (with RunState, what a checkpoint holds).
struct ProtocolPosition {
  int stage = 0;                  // 0-based index of the stage being run
  std::int64_t stage_step = 0;    // steps done in it
  double stage_start_time = 0;    // the run's time when it began
  bool stage_started = false;     // its setup was done
  NoseHooverState nose_hoover;    // the barostat of a Nose-Hoover compress (or shear) stage
  ShearState shear;               // the box deformation of a shear stage
  PourState pour;                 // the insertions of a pour stage
};

// One row of thermo.csv (per-particle energies, stress from temp/sphere + the pair virial).
struct ThermoRow {
  int stage = 0;  // 1-based
  std::int64_t step = 0;
  double time = 0, ke_trans = 0, ke_rot = 0;
  std::array<double, 6> stress{};  // xx yy zz xy xz yz
  double volume = 0, phi = 0, z_mean = 0, z_nonrattler = 0, rattler_fraction = 0;
  std::array<double, 6> box{};     // lx ly lz xy xz yz
  double strain = 0;               // a shear stage's strain reached (sim/shear.hpp); else 0
  std::int64_t n_inserted = 0;     // a pour stage's spheres placed so far (sim/pour.hpp)
  double bed_height = 0;           // and its bed's height above the floor
};
// Kinetic terms in the lab frame (each sphere's image in the primary cell) when the box moves
// (RunState::box_rate, remap v).
ThermoRow thermo_row(const RunState& s, int stage, std::int64_t step, int rattler_min_contacts);
// The thermo.csv header line (without a newline) and one row in it (17 significant digits); with
// a shear stage in the protocol (has_shear_stage) a last column, strain; with a pour stage
// (has_pour_stage) two, n_inserted and bed_height.
std::string thermo_header(bool with_strain = false, bool with_pour = false);
std::string thermo_line(const ThermoRow& r, bool with_strain = false, bool with_pour = false);

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void thermo(const ThermoRow&) {}
  virtual void snapshot(const RunState&, const ThermoRow&) {}
  // why: "converged (...)", "max_steps reached (...)", "steps done"
  virtual void stage_done(const StageSpec&, const ThermoRow&, const std::string& why) {}
  // Called after every step; returns false to stop the run where it is (a signal).
  virtual bool keep_going(const RunState&, const ProtocolPosition&) { return true; }
};

struct ProtocolResult {
  bool completed = false;   // every stage ran to its end (false: stopped by the observer)
  std::int64_t steps = 0;   // steps taken in this call
};

// The hooks of one stage (fix viscous; fix nph/sphere, whose variables live in
// position.nose_hoover; fix press/berendsen; fix deform, in position.shear, which also sets
// state.box_rate), ready for Run::setup / Run::step. Used by run_protocol and by the gate that
// compares the kernels under a moving box.
std::unique_ptr<StepHooks> make_stage_hooks(const StageSpec& stage, double dt,
                                            ProtocolPosition& position, RunState& state);

// A stage that cannot go on (StepHooks::blocked): thrown by run_protocol after the step, with the
// state and `position` consistent, so that the caller can write a checkpoint before it stops.
class StageBlocked : public NumericalError {
 public:
  using NumericalError::NumericalError;
};

// Runs the protocol's stages from `position` to the end (or until the observer says stop).
// max_overlap: blow-up limit of compress stages (relax stages start from overlapping random
// centres and are checked for non-finite values only).
ProtocolResult run_protocol(const Protocol& protocol, Run& run, ProtocolPosition& position,
                            RunObserver& observer, double max_overlap = 0.5);

}  // namespace jampack::sim
