// The particles of a periodic box sorted into a grid of cells in fractional coordinates (the
// pair-distance kernels: fast/window_counts.cpp, fast/rdf.cpp): cells indexed
// k0 + n0 (k1 + n1 k2), so that a row of cells along a is one contiguous range of sorted particles.
// Per sorted particle: its raw position (the pair test's input, as the reference's), its wrapped
// fractional position u in [0, 1)^3 and the integer wrap w with H^-1 (x - origin) = u + w.
#pragma once
#include <cstddef>
#include <vector>

#include "core/particles.hpp"

namespace jampack::fast {

struct CellGrid {
  long nc[3];
  std::vector<std::size_t> start;  // cell c holds sorted particles start[c] .. start[c+1]-1
  std::vector<std::size_t> order;  // sorted index -> input index
  std::vector<double> x, u;
  std::vector<double> wrap;        // integers as doubles (they enter the image shift m)
};

// The wrapped cell index of an unwrapped one, k = wrapped + n M, for k in [-n, 2n) (the pair
// kernels never reach further: their windows are shorter than half a period); M is the period.
inline long wrap_index(long k, long n, long& M) {
  M = k < 0 ? -1 : (k >= n ? 1 : 0);
  return k - M * n;
}

// The sorted particles in structure-of-arrays form, for the vectorised pair loops of the window
// counts and g(r): raw positions and integer wraps (as doubles), grid order.
struct GridColumns {
  std::vector<double> x, y, z, wx, wy, wz;
};
GridColumns grid_columns(const CellGrid& g);

// Cells of edge at least `cell` in every perpendicular width (at least 1 cell per axis).
CellGrid make_cell_grid(const Box& box, const Particles& particles, double cell, int threads);

}  // namespace jampack::fast
