#include "sim/random_start.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "core/memory.hpp"

namespace jampack::sim {

Snapshot random_start(std::int64_t n, double phi0, const ParticleParams& pp, std::uint64_t seed) {
  // ids, types, positions, radii, densities, images, velocities, spins, forces, torques.
  check_memory(static_cast<double>(n) * (8 + 4 + 24 + 8 + 8 + 12 + 24 + 24 + 24 + 24), 
               "the random start's particle arrays", "choose a smaller [initial] n");
  std::mt19937_64 engine(seed);
  const auto uniform = [&engine] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
  Snapshot s;
  Particles& p = s.particles;
  p.resize(static_cast<std::size_t>(n));
  p.radius.resize(n);
  p.density.assign(n, pp.density);
  std::vector<double> fraction(3 * n);
  double volume = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    double d = pp.diameter;
    if (pp.polydispersity > 0) d *= 1 + pp.polydispersity * (2 * uniform() - 1);
    p.radius[i] = 0.5 * d;
    volume += std::numbers::pi / 6 * d * d * d;
    for (int c = 0; c < 3; ++c) fraction[3 * i + c] = uniform();
  }
  const double L = std::cbrt(volume / phi0);
  s.box = Box::from_lammps(0, L, 0, L, 0, L, 0, 0, 0, "the random start's cube");
  for (std::int64_t k = 0; k < 3 * n; ++k) p.position[k] = L * fraction[k];
  p.velocity.assign(3 * n, 0.0);
  p.omega.assign(3 * n, 0.0);
  return s;
}

}  // namespace jampack::sim
