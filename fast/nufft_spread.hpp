// Stage 2 of the NUFFT: spreading the sorted points (fast/nufft_sort.hpp) onto the fine grid with
// the ES kernel's piecewise polynomial, bin by bin into private buffers that are added back with
// periodic wrapping; one instance per kernel width and polynomial degree.
#pragma once
#include <cstddef>

#include "fast/nufft_grid.hpp"

namespace jampack::fast::nufft {

using SpreadFn = void (*)(const GridShape&, const BinShape&, const double*, const double*,
                          const std::size_t*, std::size_t, std::size_t, double*);

struct Spreader {
  SpreadFn spread;
  int degree;  // coefficients are padded to this degree
};

// The spreader for kernel width w (2..16) whose coefficient table is padded to at least
// `fitted_degree`; NumericalError if there is none.
Spreader spreader_dispatch(int w, int fitted_degree);

}  // namespace jampack::fast::nufft
