#include "app/dem_state.hpp"

#include <algorithm>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/snapshot_io.hpp"

namespace jampack::app {

DemState load_dem_state(const std::string& input, long frame, const std::string& case_file) {
  DemState d;
  d.scene = read_scene(case_file);
  io::ReadOptions ro;
  ro.frame = frame;
  d.snapshot = io::read_snapshot(input, ro);
  Particles& p = d.snapshot.particles;
  const std::size_t n = p.size();
  if (!p.has_radius()) p.radius.assign(n, 0.5 * d.scene.particles.diameter);
  if (!p.has_velocity()) p.velocity.assign(3 * n, 0.0);
  if (!p.has_omega()) p.omega.assign(3 * n, 0.0);
  if (p.force.size() != 3 * n) p.force.assign(3 * n, 0.0);
  if (p.torque.size() != 3 * n) p.torque.assign(3 * n, 0.0);
  d.mass = sphere_masses(p, d.scene.particles.density);
  // The fastest mode belongs to the lightest sphere (rates ~ k/m; twisting ~ k/(m R^2)).
  if (n > 0) {
    const std::size_t light = static_cast<std::size_t>(
        std::min_element(d.mass.begin(), d.mass.end()) - d.mass.begin());
    StabilityLimit lim = stability_limit(d.scene.interaction, d.mass[light], p.radius[light]);
    if (d.scene.walls.any()) {
      const StabilityLimit wall = wall_stability_limit(d.scene.walls.law, d.mass[light], p.radius[light]);
      if (wall.dt_max < lim.dt_max) lim = wall;
    }
    if (d.scene.dt > lim.dt_max)
      throw InputError(fmt::format(
          "{}: [run] dt = {} exceeds the velocity-Verlet stability limit {:.6g} of the {} mode "
          "for the lightest sphere of {} (id {}, mass {:.6g}, radius {:.6g}); expected dt well "
          "below it",
          case_file, d.scene.dt, lim.dt_max, lim.mode, input, p.id[light], d.mass[light],
          p.radius[light]));
  }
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
    }
  }
  return d;
}

Eigen::Matrix3d pressure_tensor(const Snapshot& s, const std::vector<double>& mass,
                                const Eigen::Matrix3d& virial) {
  const Particles& p = s.particles;
  Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d v(p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
    const Eigen::Vector3d w(p.omega[3 * i], p.omega[3 * i + 1], p.omega[3 * i + 2]);
    K += mass[i] * v * v.transpose() + 0.4 * mass[i] * p.radius[i] * p.radius[i] * w * w.transpose();
  }
  return (K + virial) / s.box.volume();
}

}  // namespace jampack::app
