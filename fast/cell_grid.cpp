#include "fast/cell_grid.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/memory.hpp"

namespace jampack::fast {

using Vec = Eigen::Vector3d;

CellGrid make_cell_grid(const Box& box, const Particles& p, double cell, int threads) {
  CellGrid g;
  const std::size_t n = p.size();
  const Vec w = box.perpendicular_widths();
  // Cells of edge >= `cell`, and at most ~2 per particle (+ 27): larger cells only make the kernels
  // visit more candidates, while a tiny `cell` (a window or r_max far below the spacing) would
  // otherwise ask for more cells than memory holds.
  double nc[3];
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1.0, std::floor(std::min(w(a) / cell, 1e9)));
  const double cap = 2.0 * static_cast<double>(n) + 27.0;
  if (const double total = nc[0] * nc[1] * nc[2]; total > cap) {
    const double shrink = std::cbrt(total / cap);
    for (int a = 0; a < 3; ++a) nc[a] = std::max(1.0, std::floor(nc[a] / shrink));
  }
  for (int a = 0; a < 3; ++a) g.nc[a] = static_cast<long>(nc[a]);
  const std::size_t cells = static_cast<std::size_t>(g.nc[0] * g.nc[1] * g.nc[2]);
  // Every array here is as long as the particles (1e7: 80-240 MB each): huge pages advised, as
  // for the particle arrays themselves (core/memory.hpp).
  std::vector<std::uint32_t> cell_of;
  std::vector<double> u, wrap;
  resize_large(cell_of, n);
  resize_large(u, 3 * n);
  resize_large(wrap, 3 * n);
  const Eigen::Matrix3d& Hinv = box.inverse();
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long i = 0; i < static_cast<long>(n); ++i) {
    const Vec f = Hinv * (Vec(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]) - box.origin());
    long k[3];
    for (int a = 0; a < 3; ++a) {
      double whole = std::floor(f(a)), frac = f(a) - whole;
      if (frac >= 1) {  // f just below an integer rounds up
        frac -= 1;
        whole += 1;
      }
      u[3 * i + a] = frac;
      wrap[3 * i + a] = whole;
      k[a] = std::min(g.nc[a] - 1, static_cast<long>(frac * static_cast<double>(g.nc[a])));
    }
    cell_of[i] = static_cast<std::uint32_t>(k[0] + g.nc[0] * (k[1] + g.nc[1] * k[2]));
  }
  g.start.assign(cells + 1, 0);
  for (std::uint32_t c : cell_of) ++g.start[c + 1];
  for (std::size_t c = 0; c < cells; ++c) g.start[c + 1] += g.start[c];
  resize_large(g.order, n);
  std::vector<std::size_t> next(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) g.order[next[cell_of[i]]++] = i;
  resize_large(g.x, 3 * n);
  resize_large(g.u, 3 * n);
  resize_large(g.wrap, 3 * n);
  for (std::size_t b = 0; b < n; ++b)
    for (int a = 0; a < 3; ++a) {
      g.x[3 * b + a] = p.position[3 * g.order[b] + a];
      g.u[3 * b + a] = u[3 * g.order[b] + a];
      g.wrap[3 * b + a] = wrap[3 * g.order[b] + a];
    }
  return g;
}


GridColumns grid_columns(const CellGrid& g) {
  const std::size_t n = g.order.size();
  GridColumns c;
  for (auto* v : {&c.x, &c.y, &c.z, &c.wx, &c.wy, &c.wz}) resize_large(*v, n);
  for (std::size_t b = 0; b < n; ++b) {
    c.x[b] = g.x[3 * b];
    c.y[b] = g.x[3 * b + 1];
    c.z[b] = g.x[3 * b + 2];
    c.wx[b] = g.wrap[3 * b];
    c.wy[b] = g.wrap[3 * b + 1];
    c.wz[b] = g.wrap[3 * b + 2];
  }
  return c;
}

}  // namespace jampack::fast
