#include <cmath>
#include "compare/test_configurations.hpp"

#include <random>

namespace jampack::compare {

Snapshot random_configuration(std::size_t n, const Box& box, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Snapshot s;
  s.box = box;
  s.particles.resize(n);
  s.particles.radius.assign(n, 0.5);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d f(u(rng), u(rng), u(rng));
    const Eigen::Vector3d r = box.to_cartesian(f);
    for (int a = 0; a < 3; ++a) s.particles.position[3 * i + a] = r(a);
  }
  return s;
}

Snapshot simple_cubic(int m, double a, const Eigen::Vector3d& offset) {
  Snapshot s;
  s.box = Box::from_lammps(0, m * a, 0, m * a, 0, m * a);
  const std::size_t n = static_cast<std::size_t>(m) * m * m;
  s.particles.resize(n);
  s.particles.radius.assign(n, 0.5 * a);
  std::size_t p = 0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k, ++p) {
        const Eigen::Vector3d r =
            s.box.wrap(Eigen::Vector3d((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a) + offset);
        for (int c = 0; c < 3; ++c) s.particles.position[3 * p + c] = r(c);
      }
  return s;
}

Snapshot replicate(const Snapshot& base, int m1, int m2, int m3) {
  const Eigen::Matrix3d& H = base.box.matrix();
  Eigen::Matrix3d H2 = H;
  H2.col(0) *= m1;
  H2.col(1) *= m2;
  H2.col(2) *= m3;
  Snapshot s;
  s.box = Box::from_matrix(base.box.origin(), H2);
  const std::size_t n0 = base.particles.size();
  s.particles.resize(n0 * m1 * m2 * m3);
  const bool radius = base.particles.has_radius();
  if (radius) s.particles.radius.resize(s.particles.size());
  std::size_t p = 0;
  for (int i = 0; i < m1; ++i)
    for (int j = 0; j < m2; ++j)
      for (int k = 0; k < m3; ++k) {
        const Eigen::Vector3d shift = H * Eigen::Vector3d(i, j, k);
        for (std::size_t q = 0; q < n0; ++q, ++p) {
          for (int c = 0; c < 3; ++c)
            s.particles.position[3 * p + c] = base.particles.position[3 * q + c] + shift(c);
          s.particles.type[p] = base.particles.type[q];
          if (radius) s.particles.radius[p] = base.particles.radius[q];
        }
      }
  return s;
}

Snapshot retilt(const Snapshot& s, int p, int q, int r) {
  Eigen::Matrix3d U;
  U << 1, p, q, 0, 1, r, 0, 0, 1;
  Snapshot t = s;
  t.box = Box::from_matrix(s.box.origin(), s.box.matrix() * U);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const Eigen::Vector3d x(s.particles.position[3 * i], s.particles.position[3 * i + 1],
                            s.particles.position[3 * i + 2]);
    const Eigen::Vector3d w = t.box.wrap(x);
    for (int c = 0; c < 3; ++c) t.particles.position[3 * i + c] = w(c);
  }
  return t;
}

Snapshot random_bed(std::size_t n, double lx, double ly, double xy, double height,
                    std::uint64_t seed) {
  // The box's z extent is the bed height; z is not periodic.
  Snapshot s = random_configuration(n, Box::from_lammps(0, lx, 0, ly, 0, height, xy, 0, 0), seed);
  s.periodic = {true, true, false};
  return s;
}

Snapshot fcc(int m, double a) {
  Snapshot cell;
  cell.box = Box::from_lammps(0, a, 0, a, 0, a);
  cell.particles.resize(4);
  cell.particles.radius.assign(4, a * std::sqrt(2.0) / 4);
  const double sites[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int s = 0; s < 4; ++s)
    for (int c = 0; c < 3; ++c) cell.particles.position[3 * s + c] = sites[s][c] * a;
  return replicate(cell, m, m, m);
}

}  // namespace jampack::compare
