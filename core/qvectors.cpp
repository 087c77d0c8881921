#include "core/qvectors.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <numeric>

#include "core/errors.hpp"
#include "core/memory.hpp"

namespace jampack {

Eigen::Matrix3d reciprocal_basis(const Box& box, int dims) {
  if (dims == 3) return box.reciprocal();
  // In-plane cell H2 = [[lx, xy], [0, ly]]; B2 = 2 pi H2^{-T}, embedded with q_z = 0.
  const double lx = box.lx(), ly = box.ly(), xy = box.xy();
  const double tp = 2 * std::numbers::pi;
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  B(0, 0) = tp / lx;
  B(1, 0) = -tp * xy / (lx * ly);
  B(1, 1) = tp / ly;
  return B;
}

double half_space_vector_estimate(const Box& box, double q_max, int dims, int fold) {
  const Eigen::Matrix3d B = reciprocal_basis(box, dims);
  const double cell = dims == 3 ? std::abs(B.determinant())
                                : std::abs(B(0, 0) * B(1, 1) - B(0, 1) * B(1, 0));
  // The reciprocal cell's size, for the shell: its volume's dims-th root.
  const double spacing = std::pow(cell, 1.0 / dims) * fold;
  const double r = q_max + spacing;
  const double ball = dims == 3 ? 4.0 / 3.0 * std::numbers::pi * r * r * r : std::numbers::pi * r * r;
  return ball / (2 * cell * std::pow(fold, dims));
}

QVectorSet half_space_vectors(const Box& box, double q_max, int dims, int fold) {
  if (!(q_max > 0) || !std::isfinite(q_max))
    throw InputError(fmt::format("q_max = {} must be a positive number (inverse length)", q_max));
  if (fold < 1) throw InputError(fmt::format("fold = {} must be an integer >= 1", fold));
  if (dims != 2 && dims != 3) throw InputError(fmt::format("dims = {} must be 2 or 3", dims));
  const double estimate = half_space_vector_estimate(box, q_max, dims, fold);
  check_memory(estimate * bytes_per_q_vector,
               fmt::format("q_max = {} ({} wavevectors of the half space, about {:.3g})", q_max,
                           dims == 3 ? "3D" : "2D", estimate),
               "lower q_max (jampack sq --qmax), or take every M-th vector above q_max / M "
               "(--fold M)");
  const Eigen::Matrix3d B = reciprocal_basis(box, dims);
  // h = q . a_1 / 2 pi, so |h| <= q_max |a_1| / 2 pi (and likewise for k, l).
  const Eigen::Matrix3d& H = box.matrix();
  std::array<int, 3> bound{0, 0, 0};
  for (int i = 0; i < dims; ++i) {
    const double edge = (dims == 3) ? H.col(i).norm() : H.col(i).head<2>().norm();
    bound[i] = static_cast<int>(std::floor(q_max * edge / (2 * std::numbers::pi * fold)));
  }
  QVectorSet set;
  set.dims = dims;
  set.fold = fold;
  set.q_max = q_max;
  const double q2max = q_max * q_max * (1 + 1e-14);
  for (int h = 0; h <= bound[0]; ++h)
    for (int k = (h == 0 ? 0 : -bound[1]); k <= bound[1]; ++k)
      for (int l = ((h == 0 && k == 0) ? 0 : -bound[2]); l <= bound[2]; ++l) {
        if (h == 0 && k == 0 && l == 0) continue;
        const Eigen::Vector3d q = B * Eigen::Vector3d(fold * h, fold * k, fold * l);
        if (q.squaredNorm() > q2max) continue;
        set.hkl.push_back({fold * h, fold * k, fold * l});
        set.q.push_back(q);
        set.max_reduced[0] = std::max(set.max_reduced[0], std::abs(h));
        set.max_reduced[1] = std::max(set.max_reduced[1], std::abs(k));
        set.max_reduced[2] = std::max(set.max_reduced[2], std::abs(l));
      }
  // Sort by |q|, ties by Miller indices, so outputs are ordered and deterministic.
  std::vector<std::size_t> order(set.hkl.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> qn(set.hkl.size());
  for (std::size_t i = 0; i < qn.size(); ++i) qn[i] = set.q[i].norm();
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (qn[a] != qn[b]) return qn[a] < qn[b];
    return set.hkl[a] < set.hkl[b];
  });
  QVectorSet sorted = set;
  for (std::size_t i = 0; i < order.size(); ++i) {
    sorted.hkl[i] = set.hkl[order[i]];
    sorted.q[i] = set.q[order[i]];
  }
  sorted.q_norm.resize(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) sorted.q_norm[i] = qn[order[i]];
  return sorted;
}

std::vector<std::size_t> above(const QVectorSet& high, double q) {
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < high.size(); ++i)
    if (high.q_norm[i] > q) keep.push_back(i);
  return keep;
}

QVectorSet concatenate(const QVectorSet& low, const QVectorSet& high) {
  QVectorSet out = low;
  out.fold = 1;
  out.q_max = std::max(low.q_max, high.q_max);
  for (const std::size_t i : above(high, low.q_max)) {
    out.hkl.push_back(high.hkl[i]);
    out.q.push_back(high.q[i]);
    out.q_norm.push_back(high.q_norm[i]);
    for (int a = 0; a < 3; ++a)
      out.max_reduced[a] = std::max(out.max_reduced[a], std::abs(high.hkl[i][a]));
  }
  return out;
}

FractionalPoints fractional_points(const Box& box, const Particles& particles, int dims,
                                   double slab_lo, double slab_hi) {
  if (dims != 2 && dims != 3) throw InputError(fmt::format("dims = {} must be 2 or 3", dims));
  FractionalPoints pts;
  pts.dims = dims;
  const long n = static_cast<long>(particles.size());
  const double* r = particles.position.data();
  const Eigen::Vector3d o = box.origin();
  auto wrap01 = [](double x) {
    x -= std::floor(x);
    return x >= 1.0 ? 0.0 : x;  // floor of -tiny gives x = 1 exactly; that is the point 0
  };
  if (dims == 3) {
    // s = H^{-1} (r - origin), H^{-1} upper triangular.
    const Eigen::Matrix3d& Hi = box.inverse();
    resize_large(pts.s, 3 * static_cast<std::size_t>(n));
    double* s = pts.s.data();
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      const double dx = r[3 * i] - o(0), dy = r[3 * i + 1] - o(1), dz = r[3 * i + 2] - o(2);
      s[3 * i] = wrap01(Hi(0, 0) * dx + Hi(0, 1) * dy + Hi(0, 2) * dz);
      s[3 * i + 1] = wrap01(Hi(1, 1) * dy + Hi(1, 2) * dz);
      s[3 * i + 2] = wrap01(Hi(2, 2) * dz);
    }
    return pts;
  }
  // 2D: the in-plane cell, x = lx s1 + xy s2, y = ly s2; optionally a slab in z.
  const bool use_slab = slab_lo < slab_hi;
  pts.s.reserve(2 * static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    const double z = r[3 * i + 2];
    if (use_slab && !(z >= slab_lo && z < slab_hi)) continue;
    const double s2 = (r[3 * i + 1] - o(1)) / box.ly();
    const double s1 = (r[3 * i] - o(0) - box.xy() * s2) / box.lx();
    pts.s.push_back(wrap01(s1));
    pts.s.push_back(wrap01(s2));
  }
  return pts;
}

}  // namespace jampack
