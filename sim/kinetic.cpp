#include "sim/kinetic.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace jampack::sim {

namespace detail {

KineticPartial kinetic_block_sums(const Particles& p, const std::vector<double>& mass,
                                  bool rotation, long begin, long end) {
  // Within a block the compiler's vector order (fixed for a build, independent of the thread
  // count); the blocks are added in order by combine().
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0, s6 = 0, s7 = 0;
  if (rotation) {
#pragma omp simd reduction(+ : s0, s1, s2, s3, s4, s5, s6, s7)
    for (long i = begin; i < end; ++i) {
      const double m = mass[i], v0 = p.velocity[3 * i], v1 = p.velocity[3 * i + 1], v2 = p.velocity[3 * i + 2];
      const double I = 0.4 * m * p.radius[i] * p.radius[i];
      const double w0 = p.omega[3 * i], w1 = p.omega[3 * i + 1], w2 = p.omega[3 * i + 2];
      const double t0 = m * v0 * v0, t1 = m * v1 * v1, t2 = m * v2 * v2;
      const double r0 = I * w0 * w0, r1 = I * w1 * w1, r2 = I * w2 * w2;
      s0 += t0 + r0;
      s1 += t1 + r1;
      s2 += t2 + r2;
      s3 += m * v0 * v1 + I * w0 * w1;
      s4 += m * v0 * v2 + I * w0 * w2;
      s5 += m * v1 * v2 + I * w1 * w2;
      s6 += t0 + t1 + t2;
      s7 += r0 + r1 + r2;
    }
  } else {
#pragma omp simd reduction(+ : s0, s1, s2, s3, s4, s5, s6)
    for (long i = begin; i < end; ++i) {
      const double m = mass[i], v0 = p.velocity[3 * i], v1 = p.velocity[3 * i + 1], v2 = p.velocity[3 * i + 2];
      const double t0 = m * v0 * v0, t1 = m * v1 * v1, t2 = m * v2 * v2;
      s0 += t0;
      s1 += t1;
      s2 += t2;
      s3 += m * v0 * v1;
      s4 += m * v0 * v2;
      s5 += m * v1 * v2;
      s6 += t0 + t1 + t2;
    }
  }
  return {s0, s1, s2, s3, s4, s5, s6, s7};
}

KineticSums combine(const std::vector<KineticPartial>& parts) {
  std::array<double, 8> s{};
  for (const auto& q : parts)
    for (int k = 0; k < 8; ++k) s[k] += q[k];
  KineticSums out;
  out.tensor << s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2];
  out.translational = 0.5 * s[6];
  out.rotational = 0.5 * s[7];
  return out;
}

}  // namespace detail

KineticSums kinetic_sums(const Particles& p, const std::vector<double>& mass, bool rotation) {
  const long n = static_cast<long>(p.size());
  const long blocks = (n + detail::kinetic_block - 1) / detail::kinetic_block;
  std::vector<detail::KineticPartial> part(blocks);
  parallel_for(blocks, particle_pass_team(n), [&](long b) {
    part[b] = detail::kinetic_block_sums(p, mass, rotation, b * detail::kinetic_block,
                                         std::min(n, (b + 1) * detail::kinetic_block));
  });
  return detail::combine(part);
}

double relative_stress_deviation(const Eigen::Matrix3d& s, double P, Couple couple) {
  if (couple == Couple::iso) return std::fabs((s(0, 0) + s(1, 1) + s(2, 2)) / 3 - P) / P;
  double d = (s(0, 0) - P) * (s(0, 0) - P) + (s(1, 1) - P) * (s(1, 1) - P) + (s(2, 2) - P) * (s(2, 2) - P);
  if (couple == Couple::tri) d += 2 * (s(0, 1) * s(0, 1) + s(0, 2) * s(0, 2) + s(1, 2) * s(1, 2));
  return std::sqrt(d) / P;
}

double packing_fraction(const Particles& p, const Box& box) {
  double v = 0;
  for (double r : p.radius) v += r * r * r;
  return 4.0 / 3.0 * std::numbers::pi * v / box.volume();
}

NonRattlerKinetic non_rattler_kinetic(const Particles& p, const std::vector<double>& mass,
                                      const std::vector<int>& contacts, int min_contacts) {
  if (contacts.size() != p.size())
    throw std::logic_error("non_rattler_kinetic: contact numbers of another particle count");
  NonRattlerKinetic k;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (contacts[i] < min_contacts) continue;
    const double* v = &p.velocity[3 * i];
    k.translational += 0.5 * mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    ++k.particles;
  }
  return k;
}

Eigen::Matrix3d pressure_tensor(const Snapshot& s, const std::vector<double>& mass,
                                const Eigen::Matrix3d& virial) {
  return stress_tensor(s.box, kinetic_sums(s.particles, mass, true).tensor, virial);
}

}  // namespace jampack::sim
