#include "fast/window_counts.hpp"
#include "fast/cell_grid.hpp"
#include "core/memory.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace jampack::fast {
namespace {

using Vec = Eigen::Vector3d;
constexpr double none_lo = std::numeric_limits<double>::infinity();

// The parameters tau of the line q + tau a inside the sphere |.| < R about the origin:
// (lo, hi), empty (lo > hi) if the line misses it. A tau^2 + 2 B tau + C < R^2.
inline void line_interval(double A, double inv_A, const Vec& a, const Vec& q, double R, double& lo, double& hi) {
  const double B = a.dot(q), C = q.squaredNorm();
  const double disc = B * B - A * (C - R * R);
  if (!(disc > 0)) {
    lo = none_lo;
    hi = -none_lo;
    return;
  }
  const double root = std::sqrt(disc);
  lo = (-B - root) * inv_A;
  hi = (-B + root) * inv_A;
}


// The sorted particles' positions in the box frame, q = H u = x - origin - H w (each component
// within the largest abs row sum h of H), in single precision: the boundary test's first pass
// reads 12 bytes per candidate instead of the exact expression's 48. The image of particle i at
// the periods M is z_i = q_i - H M (|z_i| within 2 h for |M_a| <= 1), and the separation that
// WindowSeparation computes exactly is r = z_i - q_j.
struct BoxFrameColumns {
  std::vector<float> x, y, z;
};

BoxFrameColumns box_frame_columns(const CellGrid& g, const Box& box, int threads) {
  const std::size_t n = g.order.size();
  BoxFrameColumns f;
  for (auto* v : {&f.x, &f.y, &f.z}) resize_large(*v, n);
  const Eigen::Matrix3d& H = box.matrix();
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long b = 0; b < static_cast<long>(n); ++b) {
    const Vec q = H * Vec(g.u[3 * b], g.u[3 * b + 1], g.u[3 * b + 2]);
    f.x[b] = static_cast<float>(q(0));
    f.y[b] = static_cast<float>(q(1));
    f.z[b] = static_cast<float>(q(2));
  }
  return f;
}

// A bound e on |r_f - r| per component, r_f = fl(z_i) - fl(q_j) before the float subtraction's
// own rounding (a relative 2^-24 of r_f): the rounding of q_j and z_i to float (2^-24 3 h
// together) and the double rounding between H u and x - origin - H w (below 2^-50 (|x|_max + 2 h)).
double float_separation_error(const Box& box, const Particles& p) {
  double x_max = 0;
  for (double x : p.position) x_max = std::max(x_max, std::abs(x));
  const double h = box.matrix().cwiseAbs().rowwise().sum().maxCoeff();
  return std::ldexp(3.0 * h, -24) + std::ldexp(x_max + 2.0 * h, -50);
}

// The decision band of the single-precision test for windows of radius R (e: the bound of
// float_separation_error): centres whose single-precision distance d_f is below R - delta are
// inside for certain, above R + delta outside for certain, and the rest (a fraction ~delta / cell
// of the candidates) go to the exact test. The float subtraction and squared sum add a relative
// 2^-22 at most to d_f; delta is four times the sum of both.
struct FloatBand {
  float inside2, outside2;  // (R - delta)^2 (0 if R <= delta), (R + delta)^2, rounded outwards
};

FloatBand float_band(double R, double e) {
  const double delta = 4.0 * (std::sqrt(3.0) * e + std::ldexp(R, -20));
  const double lo = std::max(0.0, R - delta), hi = R + delta;
  FloatBand band;
  band.inside2 = std::nextafter(static_cast<float>(lo * lo), 0.0f);
  band.outside2 = std::nextafter(static_cast<float>(hi * hi), std::numeric_limits<float>::infinity());
  return band;
}

// The number of particles j in [first, last) within R of x_i at the image shift t - w_j (t = w_i +
// M), by WindowSeparation's expression (squared_upper: the same bits as the reference's), decided
// first in single precision on the box-frame positions (z_i = q_i - H M against q_j): only the
// centres inside the float band around R are tested exactly.
inline std::uint64_t inside_count(const GridColumns& c, const BoxFrameColumns& f, const double* H, const double* xi,
                                  double t0, double t1, double t2, const float* zi, std::size_t first,
                                  std::size_t last, double R2, const FloatBand& band) {
  const float z0 = zi[0], z1 = zi[1], z2 = zi[2], in2 = band.inside2, out2 = band.outside2;
  const float *fx = f.x.data(), *fy = f.y.data(), *fz = f.z.data();
  unsigned inside = 0, unsure = 0;
#pragma omp simd reduction(+ : inside, unsure)
  for (std::size_t j = first; j < last; ++j) {
    const float dx = z0 - fx[j], dy = z1 - fy[j], dz = z2 - fz[j];
    const float d2 = dx * dx + dy * dy + dz * dz;
    inside += d2 < in2;
    unsure += (d2 >= in2) & (d2 < out2);
  }
  if (unsure == 0) return inside;
  // Recounted whole, so that the count does not rely on this loop rounding as the vector loop
  // did (each float decision is safe on its own).
  const double x0 = xi[0], x1 = xi[1], x2 = xi[2];
  const double *x = c.x.data(), *y = c.y.data(), *z = c.z.data(), *wx = c.wx.data(), *wy = c.wy.data(), *wz = c.wz.data();
  inside = 0;
  for (std::size_t j = first; j < last; ++j) {
    const float dx = z0 - fx[j], dy = z1 - fy[j], dz = z2 - fz[j];
    const float d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < in2)
      ++inside;
    else if (d2 < out2)
      inside += WindowSeparation::squared_upper(H, x0 - x[j], x1 - y[j], x2 - z[j], t0 - wx[j], t1 - wy[j], t2 - wz[j]) < R2;
  }
  return inside;
}

}  // namespace

WindowCounts window_counts(const Box& box, const Particles& p, const std::vector<double>& radii,
                           int threads, double cell_size) {
  if (threads <= 0) threads = omp_get_max_threads();
  const std::size_t n = p.size();
  WindowCounts out;
  out.radius = radii;
  out.count.resize(radii.size());
  for (auto& counts : out.count) resize_large(counts, n);  // written in grid order: scattered
  if (n == 0) return out;
  const double cell = cell_size > 0 ? cell_size : 5.0 * std::cbrt(box.volume() / static_cast<double>(n));
  const CellGrid g = make_cell_grid(box, p, cell, threads);
  const long n0 = g.nc[0], n1 = g.nc[1], n2 = g.nc[2];
  const Eigen::Matrix3d& H = box.matrix();
  const Vec a0 = H.col(0), a1 = H.col(1), a2 = H.col(2);
  const Vec widths = box.perpendicular_widths();
  const double A = a0.squaredNorm(), inv_A = 1.0 / A;
  // The row cross-section's radius about its axis: the largest |+-a1/(2 n1) +- a2/(2 n2)|.
  const double rho_row = std::max((a1 / (2.0 * n1) + a2 / (2.0 * n2)).norm(), (a1 / (2.0 * n1) - a2 / (2.0 * n2)).norm());
  // Margin of the geometry: far above the rounding of positions and of the binning, far below a
  // cell. Cells within it of the sphere's surface are tested particle by particle.
  const double margin = 1e-9 * (1.0 + H.cwiseAbs().maxCoeff());
  const WindowSeparation separation(box);
  const double* Hm = separation.upper_matrix();
  const GridColumns c = grid_columns(g);
  const BoxFrameColumns f = box_frame_columns(g, box, threads);
  const double e = float_separation_error(box, p);
  std::vector<FloatBand> bands;
  for (double R : radii) bands.push_back(float_band(R, e));

#pragma omp parallel num_threads(threads)
  {
    std::vector<double> line_lo, line_hi;
    std::vector<std::uint32_t> local(radii.size());
#pragma omp for schedule(dynamic, 64)
    for (long b = 0; b < static_cast<long>(n); ++b) {
      const double* xi = &g.x[3 * b];
      const double ui0 = g.u[3 * b], ui1 = g.u[3 * b + 1], ui2 = g.u[3 * b + 2];
      const double* wi = &g.wrap[3 * b];
      const Vec qi = H * Vec(ui0, ui1, ui2);  // the box-frame position, as box_frame_columns
      for (std::size_t k = 0; k < radii.size(); ++k) {
        const double R = radii[k], R2 = R * R, R_in = R - margin, R_out = R + margin;
        // Rows within the sphere's extent along b and c (fractional +-R/w).
        const long lo1 = static_cast<long>(std::floor((ui1 - R_out / widths(1)) * n1));
        const long hi1 = static_cast<long>(std::floor((ui1 + R_out / widths(1)) * n1));
        const long lo2 = static_cast<long>(std::floor((ui2 - R_out / widths(2)) * n2));
        const long hi2 = static_cast<long>(std::floor((ui2 + R_out / widths(2)) * n2));
        const long m1 = hi1 - lo1 + 2, m2 = hi2 - lo2 + 2;  // corner lines per axis
        line_lo.resize(m1 * m2);
        line_hi.resize(m1 * m2);
        for (long j2 = 0; j2 < m2; ++j2)
          for (long j1 = 0; j1 < m1; ++j1) {
            const Vec q = a1 * (static_cast<double>(lo1 + j1) / n1 - ui1) + a2 * (static_cast<double>(lo2 + j2) / n2 - ui2);
            line_interval(A, inv_A, a0, q, R_in, line_lo[j2 * m1 + j1], line_hi[j2 * m1 + j1]);
          }
        std::uint64_t total = 0;
        for (long r2 = lo2; r2 <= hi2; ++r2) {
          long M2 = 0;
          const long c2 = wrap_index(r2, n2, M2);
          for (long r1 = lo1; r1 <= hi1; ++r1) {
            long M1 = 0;
            const long c1 = wrap_index(r1, n1, M1);
            // Cells the sphere can reach: the row's axis within R_out + rho_row.
            const Vec q = a1 * ((r1 + 0.5) / n1 - ui1) + a2 * ((r2 + 0.5) / n2 - ui2);
            double c_lo, c_hi;
            line_interval(A, inv_A, a0, q, R_out + rho_row, c_lo, c_hi);
            if (!(c_lo <= c_hi)) continue;
            const long k_lo = static_cast<long>(std::floor((c_lo + ui0) * n0));
            const long k_hi = static_cast<long>(std::floor((c_hi + ui0) * n0));
            // Cells wholly inside: both ends within all four corner lines' intervals.
            const long j1 = r1 - lo1, j2 = r2 - lo2;
            const double F_lo = std::max({line_lo[j2 * m1 + j1], line_lo[j2 * m1 + j1 + 1],
                                          line_lo[(j2 + 1) * m1 + j1], line_lo[(j2 + 1) * m1 + j1 + 1]});
            const double F_hi = std::min({line_hi[j2 * m1 + j1], line_hi[j2 * m1 + j1 + 1],
                                          line_hi[(j2 + 1) * m1 + j1], line_hi[(j2 + 1) * m1 + j1 + 1]});
            long f_lo = k_hi + 1, f_hi = k_hi;  // empty
            if (F_lo < F_hi) {
              f_lo = std::max(k_lo, static_cast<long>(std::ceil((F_lo + ui0) * n0)));
              f_hi = std::min(k_hi, static_cast<long>(std::floor((F_hi + ui0) * n0)) - 1);
              if (f_lo > f_hi) f_lo = k_hi + 1, f_hi = k_hi;
            }
            const std::size_t row = static_cast<std::size_t>(n0 * (c1 + n1 * c2));
            if (f_lo <= f_hi) {
              // Bulk: a run of fewer than n0 cells (its length is below 2R/w0 < 1 of the row),
              // possibly wrapping once.
              long M0 = 0;
              const long a = wrap_index(f_lo, n0, M0), len = f_hi - f_lo + 1;
              if (a + len <= n0) {
                total += g.start[row + a + len] - g.start[row + a];
              } else {
                total += g.start[row + n0] - g.start[row + a];
                total += g.start[row + a + len - n0] - g.start[row];
              }
            }
            // Boundary cells, particle by particle, each at the shift of its image visited:
            // m = w_i + (the periods between the visited cell and its wrapped one) - w_j. The
            // cells of a run [A, B] of one period hold one contiguous range of sorted particles.
            // In the box frame the same image is at z_i = q_i - H M.
            const double s0 = wi[0], s1 = wi[1] + static_cast<double>(M1), s2 = wi[2] + static_cast<double>(M2);
            const auto test_run = [&](long A, long B) {
              for (long M0 = -1; M0 <= 1; ++M0) {
                const long lo = std::max(A, M0 * n0), hi = std::min(B, M0 * n0 + n0 - 1);
                if (lo > hi) continue;
                const std::size_t first = g.start[row + (lo - M0 * n0)], last = g.start[row + (hi - M0 * n0) + 1];
                const Vec zi = qi - H * Vec(static_cast<double>(M0), static_cast<double>(M1), static_cast<double>(M2));
                const float zf[3] = {static_cast<float>(zi(0)), static_cast<float>(zi(1)), static_cast<float>(zi(2))};
                total += inside_count(c, f, Hm, xi, s0 + static_cast<double>(M0), s1, s2, zf, first, last, R2, bands[k]);
              }
            };
            if (f_lo <= f_hi) {
              test_run(k_lo, f_lo - 1);
              test_run(f_hi + 1, k_hi);
            } else {
              test_run(k_lo, k_hi);
            }
          }
        }
        local[k] = static_cast<std::uint32_t>(total - 1);  // every window holds its own centre
      }
      for (std::size_t k = 0; k < radii.size(); ++k) out.count[k][g.order[b]] = local[k];
    }
  }
  return out;
}

}  // namespace jampack::fast
