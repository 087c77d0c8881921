#include "sim/spatial_sort.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jampack::sim {

std::vector<std::size_t> cell_order(const Box& box, const std::vector<double>& position,
                                    const std::vector<std::int64_t>& id, double cell_size) {
  const std::size_t n = id.size();
  if (position.size() != 3 * n)
    throw std::logic_error("cell_order: positions and ids of different particle counts");
  const Eigen::Vector3d widths = box.perpendicular_widths();
  long nc[3];
  for (int a = 0; a < 3; ++a)
    nc[a] = std::max(1L, static_cast<long>(std::floor(widths(a) / cell_size)));
  // A dilute box gets at most about 4 cells per particle, as the contact kernel's grid
  // (fast/contact_list.cpp): the order only serves locality, and a grid of the volume (N = 2e5 at
  // phi0 = 0.001: 8e7 cells) would cost more memory than the particles.
  const double cells_wanted = static_cast<double>(nc[0]) * nc[1] * nc[2], most = 4.0 * n + 64;
  if (cells_wanted > most) {
    const double shrink = std::cbrt(cells_wanted / most);
    for (int a = 0; a < 3; ++a) nc[a] = std::max(1L, static_cast<long>(std::floor(nc[a] / shrink)));
  }
  std::vector<std::size_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d s = box.to_fractional(
        Eigen::Vector3d(position[3 * i], position[3 * i + 1], position[3 * i + 2]));
    long c[3];
    for (int a = 0; a < 3; ++a) {
      const double w = s(a) - std::floor(s(a));
      c[a] = std::min(nc[a] - 1, static_cast<long>(w * nc[a]));
    }
    key[i] = static_cast<std::size_t>((c[2] * nc[1] + c[1]) * nc[0] + c[0]);
  }
  const std::size_t cells = static_cast<std::size_t>(nc[0] * nc[1] * nc[2]);
  std::vector<std::size_t> begin(cells + 1, 0);
  for (std::size_t k : key) ++begin[k + 1];
  for (std::size_t c = 0; c < cells; ++c) begin[c + 1] += begin[c];
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[begin[key[i]]++] = i;
  // Within a cell (a few particles), by id: insertion sort of each cell's run. After the loop
  // above begin[c] is the end of cell c's run, and cell c starts where cell c - 1 ends.
  for (std::size_t c = 0, start = 0; c < cells; start = begin[c], ++c)
    for (std::size_t k = start + 1; k < begin[c]; ++k)
      for (std::size_t m = k; m > start && id[order[m]] < id[order[m - 1]]; --m)
        std::swap(order[m], order[m - 1]);
  return order;
}

double sort_cell_size(const Particles& p, double skin) {
  double r_max = 0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  return 2 * r_max + skin;
}

std::vector<std::size_t> id_order(const Particles& p) {
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return p.id[i] < p.id[j]; });
  return order;
}

void permute(Particles& p, std::vector<double>& mass, const std::vector<std::size_t>& order) {
  permute_rows(p.id, order, 1);
  permute_rows(p.type, order, 1);
  permute_rows(p.position, order, 3);
  permute_rows(p.radius, order, 1);
  permute_rows(p.density, order, 1);
  permute_rows(p.image, order, 3);
  permute_rows(p.velocity, order, 3);
  permute_rows(p.omega, order, 3);
  permute_rows(p.force, order, 3);
  permute_rows(p.torque, order, 3);
  permute_rows(mass, order, 1);
}

void permute(Snapshot& s, std::vector<double>& mass, const std::vector<std::size_t>& order) {
  if (s.list_reference_position.size() == 3 * order.size()) permute_rows(s.list_reference_position, order, 3);
  permute(s.particles, mass, order);
}

}  // namespace jampack::sim
