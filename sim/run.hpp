// The state of a DEM run and one velocity-Verlet step of it (LAMMPS run / fix nve/sphere, with the
// places where fix nh, fix viscous and fix press/berendsen act). Used by `jampack nve` (no hooks)
// and by the protocol stages of `jampack run` (sim/stages.hpp).
//
// One step, with the hooks where LAMMPS calls its fixes:
//   first_kick          v += dt/2 F/m, w += dt/2 tau/I (fix nh: chain, eps_dot half-step,
//                       velocity scaling first, in the same pass)
//   drift               x += dt v (fix nh wraps it in its half-step box remaps, one pass)
//   forces of the new state (springs advance by dt); re-sort the particles by cell when the
//   neighbour list is rebuilt from the current positions (springs follow by id)
//   post_force          (fix viscous: F -= gamma v)
//   second_kick         v += dt/2 F/m, w += dt/2 tau/I (fix nh: then velocity scaling and K in
//                       the same pass, eps_dot half-step, chain)
//   end_of_step         (fix nh: box flip; press/berendsen)
// Every particle loop is element-wise and every sum an ordered reduction, so any thread count
// gives the same bits.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/contact_forces.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"
#include "sim/scene_forces.hpp"
#include "sim/verlet.hpp"

namespace jampack::sim {

struct RunState {
  Snapshot snapshot;          // box, particles, step, time, springs, list reference
  std::vector<double> mass;   // per particle, in the particles' current order
  ContactForces forces;       // of the last force call: virial, contact numbers, overlaps
  // The box velocity H_dot (1/time x length) that images across the periodic boundaries move with
  // (Lees-Edwards: a shear stage under remap v, sim/shear.hpp); zero otherwise.
  Eigen::Matrix3d box_rate = Eigen::Matrix3d::Zero();
};

class StepHooks {
 public:
  virtual ~StepHooks() = default;
  // The half-kicks; a barostat fuses its velocity scaling with them.
  virtual void first_kick(RunState& s, double dt, Rotation rotation);
  virtual void second_kick(RunState& s, double dt, Rotation rotation);
  // x += dt v; a barostat replaces it by its remap, the drift and its remap.
  virtual void drift(RunState& s, double dt);
  virtual void post_force(RunState&) {}
  virtual void end_of_step(RunState&) {}
  // Non-empty once the stage cannot go on (a pour's batch that found no place): the run then ends
  // after this step, its state consistent (sim/stages.cpp throws StageBlocked with the reason).
  virtual std::string blocked() const { return {}; }
};

class Run {
 public:
  // The kernel ("fast" | "reference"), its skin (length) and threads; the springs and neighbour
  // list reference recorded in state.snapshot are taken over (a continued run). max_radius: the
  // largest radius the run will hold, for a run whose spheres arrive later (a pour): the cells of
  // the spatial sort are then 2 max_radius + skin from the start, whatever is in the box.
  Run(const SceneLaw& law, double dt, const std::string& kernel, double skin, int threads,
      RunState& state, double max_radius = 0);
  // LAMMPS's setup at the start of a run command: the forces of the current state with the
  // springs not advanced, then post_force. Skipped by a continued `nve` whose state carries its
  // forces (then a continued run equals an uninterrupted one bit for bit).
  void setup(StepHooks* hooks = nullptr);
  void step(StepHooks* hooks = nullptr);
  // Writes the springs and the list reference into state.snapshot (before it is saved).
  void store_springs();
  RunState& state() { return state_; }
  double dt() const { return dt_; }
  const SceneLaw& law() const { return law_; }
  std::string kernel_description() const { return engine_->description(); }
  // Neighbour-list builds of this Run so far (0 for the reference kernel, which keeps no list).
  std::size_t list_builds() const { return engine_->list_builds(); }
  // The box of the kernel's last list build (origin, row-major matrix), for a checkpoint.
  std::vector<double> list_box() const { return engine_->list_reference_box(); }
  // Frees the kernel's lists (before a large write); the Run cannot step afterwards.
  void release_kernel() { engine_.reset(); }

 private:
  void compute_forces(bool update);
  SceneLaw law_;
  double dt_, skin_, sort_cell_size_ = 0;  // sim::sort_cell_size of the particles
  RunState& state_;
  std::unique_ptr<SceneForces> engine_;
  bool rotation_;
};

// A state that has left the model's range: non-finite positions, velocities, spins or forces, or
// an overlap beyond max_overlap of the smaller radius (max_overlap <= 0: not checked). Throws
// NumericalError naming the step, the particle and `remedy`.
void check_blow_up(const Snapshot& s, const ContactForces& f, double max_overlap, long step,
                   double dt, const std::string& overlap_option);

}  // namespace jampack::sim
