#include "core/particles.hpp"

#include <cmath>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/memory.hpp"

#include <algorithm>

namespace jampack {

void Particles::resize(std::size_t n) {
  resize_large(id, n);
  for (std::size_t i = 0; i < n; ++i) id[i] = static_cast<std::int64_t>(i + 1);
  resize_large(type, n);
  std::fill(type.begin(), type.end(), 1);
  if (position.size() != 3 * n) {  // positions already read (moved in) are kept
    resize_large(position, 3 * n);
    std::fill(position.begin(), position.end(), 0.0);
  }
}

std::vector<double> sphere_masses(const Particles& p, double default_density) {
  if (!p.has_radius())
    throw InputError("sphere masses need radii; the input gave none (radius or diameter column)");
  std::vector<double> m(p.size());
  for (std::size_t i = 0; i < m.size(); ++i)
    m[i] = 4.0 / 3.0 * 3.14159265358979323846 * p.radius[i] * p.radius[i] * p.radius[i] *
           (p.has_density() ? p.density[i] : default_density);
  return m;
}

void Particles::validate(const std::string& where) const {
  const std::size_t n = size();
  auto check_size = [&](const auto& v, std::size_t per, const char* name) {
    if (!v.empty() && v.size() != per * n)
      throw InputError(fmt::format("{}: {} has {} values, expected {} ({} per particle)", where,
                                   name, v.size(), per * n, per));
  };
  check_size(type, 1, "type");
  if (position.size() != 3 * n)
    throw InputError(fmt::format("{}: position has {} values, expected {}", where,
                                 position.size(), 3 * n));
  check_size(radius, 1, "radius");
  check_size(density, 1, "density");
  check_size(image, 3, "image");
  check_size(velocity, 3, "velocity");
  check_size(omega, 3, "omega");
  auto check_finite = [&](const std::vector<double>& v, std::size_t per, const char* name) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw InputError(fmt::format("{}: {} of particle id {} is {}, expected a finite number",
                                     where, name, id[i / per], v[i]));
  };
  check_finite(position, 3, "position");
  check_finite(radius, 1, "radius");
  check_finite(density, 1, "density");
  check_finite(velocity, 3, "velocity");
  check_finite(omega, 3, "angular velocity");
  for (std::size_t i = 0; i < radius.size(); ++i)
    if (!(radius[i] > 0))
      throw InputError(fmt::format("{}: radius of particle id {} is {}, expected > 0", where,
                                   id[i], radius[i]));
}

}  // namespace jampack
