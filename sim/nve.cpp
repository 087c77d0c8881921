#include "sim/nve.hpp"

#include <chrono>

#include "core/memory.hpp"
#include "sim/kinetic.hpp"
#include "sim/run.hpp"
#include "sim/run_checks.hpp"
#include "sim/scene_forces.hpp"
#include "sim/spatial_sort.hpp"

namespace jampack::sim {

NveResult run_nve(RunState& state, const Scene& scene, const NveOptions& o) {
  const std::size_t n = state.snapshot.particles.size();
  const double dt = scene.dt;
  const bool restart = !state.snapshot.contact_history.empty() || !state.snapshot.wall_history.empty();
  Run run(SceneLaw(scene), dt, o.kernel, list_skin(o.skin, scene.particles), threads_or_all(o.threads), state);
  // LAMMPS's setup: forces of the current state, springs not advanced. A state written by jampack
  // nve carries its forces and springs: then the setup is skipped so that a continued run equals
  // an uninterrupted one bit for bit.
  const bool have_forces = restart && state.snapshot.particles.force.size() == 3 * n;
  if (!have_forces) run.setup();
  check_forces_finite(state.snapshot, state.forces, o.input);
  const auto t0 = std::chrono::steady_clock::now();
  for (long step = 1; step <= o.steps; ++step) {
    run.step();
    check_blow_up(state.snapshot, state.forces, o.max_overlap, step, dt, o.max_overlap_name);
  }
  NveResult r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.snapshot.time += o.steps * dt;
  run.store_springs();
  // The kernel's list is not needed for writing: free it first (the write is the peak otherwise).
  r.kernel = run.kernel_description();
  run.release_kernel();
  // In id order, as `jampack run`'s files; a run continued from the file re-derives the particle
  // order of this one from the list reference (sim::Run), so the order is not needed.
  permute(state.snapshot, state.mass, id_order(state.snapshot.particles));
  r.pressure = pressure_tensor(state.snapshot, state.mass, state.forces.virial);
  return r;
}

}  // namespace jampack::sim
