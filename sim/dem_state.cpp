#include "sim/dem_state.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/run_directory.hpp"
#include "core/io/snapshot_io.hpp"
#include "sim/pour.hpp"
#include "sim/random_start.hpp"
#include "sim/kinetic.hpp"
#include "sim/run_checks.hpp"
#include "sim/scene_forces.hpp"

namespace jampack::sim {

DemState load_dem_state(const std::string& input, long frame, const std::string& case_file) {
  return load_dem_state(input, frame, read_scene(case_file), case_file);
}

DemState load_dem_state(const std::string& input, long frame, const Scene& scene, const std::string& case_file) {
  io::ReadOptions ro;
  ro.frame = frame;
  return dem_state_of(io::read_snapshot(input, ro), scene, case_file, input);
}

DemState dem_state_of(Snapshot snapshot, const Scene& scene, const std::string& case_file, const std::string& input) {
  DemState d;
  d.scene = scene;
  d.snapshot = std::move(snapshot);
  Particles& p = d.snapshot.particles;
  const std::size_t n = p.size();
  const std::string scene_now = describe_scene(d.scene);
  const bool has_state = !d.snapshot.contact_history.empty() || !d.snapshot.wall_history.empty() ||
                         p.force.size() == 3 * n;
  if (has_state && !d.snapshot.scene_parameters.empty())
    check_same_scene(d.snapshot.scene_parameters, d.scene, input, case_file,
                     "continue it with the case file it was run with, or start afresh from its positions "
                     "(jampack convert it to .data)");
  d.snapshot.scene_parameters = scene_now;
  if (!p.has_radius()) p.radius.assign(n, 0.5 * d.scene.particles.diameter);
  if (!p.has_velocity()) p.velocity.assign(3 * n, 0.0);
  if (!p.has_omega()) p.omega.assign(3 * n, 0.0);
  if (p.force.size() != 3 * n) p.force.assign(3 * n, 0.0);
  if (p.torque.size() != 3 * n) p.torque.assign(3 * n, 0.0);
  d.mass = sphere_masses(p, d.scene.particles.density);
  check_time_step(d.scene, p, d.mass, case_file, input);
  if (d.scene.walls.any()) {
    d.snapshot.periodic = {true, true, false};
    const WallParams& w = d.scene.walls;
    for (std::size_t i = 0; i < n; ++i) {
      const double z = p.position[3 * i + 2];
      if ((w.lower && !(z > w.z_lower)) || (w.upper && !(z < w.z_upper)))
        throw InputError(fmt::format(
            "{}: particle id {} at z = {} is not between the walls of {} ({}); expected every "
            "centre strictly inside",
            input, p.id[i], z, case_file,
            w.lower && w.upper ? fmt::format("zlo = {}, zhi = {}", w.z_lower, w.z_upper)
            : w.lower          ? fmt::format("zlo = {}", w.z_lower)
                               : fmt::format("zhi = {}", w.z_upper)));
      // A sphere pressed more than half its radius into a wall (a packing made periodic in z
      // and put between walls at its box faces): its first wall force would blow the state up.
      const double r = p.radius[i];
      const double into = std::max(w.lower ? r - (z - w.z_lower) : 0.0, w.upper ? r - (w.z_upper - z) : 0.0);
      if (into > 0.5 * r)
        throw InputError(fmt::format(
            "{}: particle id {} at z = {} overlaps a wall of {} by {:.3g} of its radius: the state was not made "
            "between these walls (a packing periodic in z?); expected overlaps below half a radius, e.g. walls "
            "at least a radius outside the centres",
            input, p.id[i], z, case_file, into / r));
    }
  }
  return d;
}

RunState make_initial_state(const Protocol& protocol, const std::string& case_file,
                                 std::string& description, std::string& input) {
  RunState state;
  const Scene& scene = protocol.scene;
  input.clear();
  if (protocol.initial.kind == InitialSpec::Kind::random) {
    state.snapshot = random_start(protocol.initial.n, protocol.initial.phi0, scene.particles,
                                       protocol.seed);
    state.mass = sphere_masses(state.snapshot.particles, scene.particles.density);
    check_time_step(scene, state.snapshot.particles, state.mass, case_file, "the random start");
    description = fmt::format("random: n = {}, phi0 = {}, seed = {}, polydispersity = {}",
                              protocol.initial.n, protocol.initial.phi0, protocol.seed,
                              scene.particles.polydispersity);
  } else if (protocol.initial.kind == InitialSpec::Kind::empty) {
    state.snapshot = empty_pour_box(protocol);
    description = fmt::format("empty: box_xy = [{}, {}] above the floor at z = {}", protocol.initial.box_xy[0],
                              protocol.initial.box_xy[1], scene.walls.z_lower);
  } else {
    DemState d = load_dem_state(protocol.initial.file, protocol.initial.frame, scene, case_file);  // the scene read once
    state.snapshot = std::move(d.snapshot);
    state.mass = std::move(d.mass);
    input = protocol.initial.file;
    description = fmt::format("file: {} (frame {})", protocol.initial.file, protocol.initial.frame);
  }
  state.snapshot.triclinic_box = has_triclinic_stage(protocol);
  state.snapshot.scene_parameters = describe_scene(scene);
  return state;
}

StateForces forces_of_state(const DemState& d, const std::string& kernel, double skin, int threads,
                            bool per_particle_virial, const std::string& input, Springs springs) {
  StateForces out;
  auto engine = make_scene_forces(kernel, SceneLaw(d.scene), list_skin(skin, d.scene.particles), threads);
  engine->set_per_particle_virial(per_particle_virial);
  if (springs == Springs::of_state) {
    engine->set_history(d.snapshot.contact_history);
    engine->set_wall_history(d.snapshot.wall_history);
  }
  engine->compute(d.snapshot.box, d.snapshot.particles, d.mass, d.scene.dt, false, out.forces);
  check_forces_finite(d.snapshot, out.forces, input);
  out.pressure = pressure_tensor(d.snapshot, d.mass, out.forces.virial);
  out.kernel_description = engine->description();
  return out;
}

}  // namespace jampack::sim
