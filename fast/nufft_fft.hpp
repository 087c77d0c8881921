// Stage 3 of the NUFFT: the in-place real-to-complex FFT of the fine grid (FFTW, threads). Plans
// are made once per grid shape and thread count (FFTW_ESTIMATE, deterministic) and reused by every
// later pass through FFTW's new-array execute; grids come from fftw_alloc_real, so every grid has
// the alignment the plan was made for.
#pragma once
#include <fftw3.h>

#include "fast/nufft_grid.hpp"

namespace jampack::fast::nufft {

struct FftwFree {
  void operator()(double* p) const { fftw_free(p); }
};

// Transforms grid G (g.reals() doubles from fftw_alloc_real) in place: afterwards it holds
// g.n1 / 2 + 1 complex values per row (FFTW's r2c layout). NumericalError if FFTW cannot plan.
void fft_in_place(double* G, const GridShape& g, int threads);

}  // namespace jampack::fast::nufft
