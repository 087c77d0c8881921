#include "sim/kinetic.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace jampack::sim {

namespace {
constexpr long block = 2048;  // particles per partial sum (fixed: the reduction order)
}

KineticSums kinetic_sums(const Particles& p, const std::vector<double>& mass, bool rotation) {
  const long n = static_cast<long>(p.size());
  const long blocks = (n + block - 1) / block;
  // Per block: K_xx K_yy K_zz K_xy K_xz K_yz (translation + rotation), sum m v^2, sum I w^2.
  std::vector<std::array<double, 8>> part(blocks);
#pragma omp parallel for schedule(static) if (n > 50000)
  for (long b = 0; b < blocks; ++b) {
    std::array<double, 8> s{};
    for (long i = b * block; i < std::min(n, (b + 1) * block); ++i) {
      const double m = mass[i], *v = &p.velocity[3 * i];
      const double t0 = m * v[0] * v[0], t1 = m * v[1] * v[1], t2 = m * v[2] * v[2];
      s[0] += t0;
      s[1] += t1;
      s[2] += t2;
      s[3] += m * v[0] * v[1];
      s[4] += m * v[0] * v[2];
      s[5] += m * v[1] * v[2];
      s[6] += t0 + t1 + t2;
      if (rotation) {
        const double I = 0.4 * m * p.radius[i] * p.radius[i], *w = &p.omega[3 * i];
        const double r0 = I * w[0] * w[0], r1 = I * w[1] * w[1], r2 = I * w[2] * w[2];
        s[0] += r0;
        s[1] += r1;
        s[2] += r2;
        s[3] += I * w[0] * w[1];
        s[4] += I * w[0] * w[2];
        s[5] += I * w[1] * w[2];
        s[7] += r0 + r1 + r2;
      }
    }
    part[b] = s;
  }
  std::array<double, 8> s{};
  for (const auto& q : part)
    for (int k = 0; k < 8; ++k) s[k] += q[k];
  KineticSums out;
  out.tensor << s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2];
  out.translational = 0.5 * s[6];
  out.rotational = 0.5 * s[7];
  return out;
}

double relative_stress_deviation(const Eigen::Matrix3d& s, double P) {
  const double d = (s(0, 0) - P) * (s(0, 0) - P) + (s(1, 1) - P) * (s(1, 1) - P) +
                   (s(2, 2) - P) * (s(2, 2) - P) +
                   2 * (s(0, 1) * s(0, 1) + s(0, 2) * s(0, 2) + s(1, 2) * s(1, 2));
  return std::sqrt(d) / P;
}

double packing_fraction(const Particles& p, const Box& box) {
  double v = 0;
  for (double r : p.radius) v += r * r * r;
  return 4.0 / 3.0 * std::numbers::pi * v / box.volume();
}

}  // namespace jampack::sim
