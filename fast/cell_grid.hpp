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

// The sorted particles' positions in the box frame, q = H u = x - origin - H w (each component
// within the largest abs row sum h of H), in single precision: the pair kernels' first pass
// reads 12 bytes per candidate instead of the exact expression's 48. The image of particle i at
// the periods M is z_i = q_i - H M (|z_i| within 2 h for |M_a| <= 1), and the separation that
// WindowSeparation computes exactly is r = z_i - q_j.
struct BoxFrameColumns {
  std::vector<float> x, y, z;
};
BoxFrameColumns box_frame_columns(const CellGrid& g, const Box& box, int threads);

// A bound e on |r_f - r| per component, r_f = fl(z_i) - fl(q_j) before the float subtraction's
// own rounding (a relative 2^-24 of r_f): the rounding of q_j and z_i to float (2^-24 3 h
// together) and the double rounding between H u and x - origin - H w (below 2^-50 (|x|_max + 2 h)).
double float_separation_error(const Box& box, const Particles& particles);

// Cells of edge at least `cell` in every perpendicular width (at least 1 cell per axis).
CellGrid make_cell_grid(const Box& box, const Particles& particles, double cell, int threads);

}  // namespace jampack::fast
