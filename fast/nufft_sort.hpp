// Stage 1 of the NUFFT ("set points"): the points sorted by spreading bin, in grid units relative to
// their bin, and the slabs of bins that the spreader runs in parallel (two parities, so no two
// threads ever write the same cell: the same bits for any thread count).
#pragma once
#include <cstddef>
#include <vector>

#include "core/memory.hpp"
#include "core/qvectors.hpp"
#include "fast/nufft_grid.hpp"

namespace jampack::fast::nufft {

// Points sorted by bin (bins ordered outer axis slowest, x fastest), coordinates in grid units
// relative to the first cell of their bin, dims per point side by side (the scatter of the sort
// writes one 16- or 24-byte run per point: as three arrays it missed the cache three times).
struct SortedPoints {
  BinShape bins;
  UninitializedArray<double> u;  // u[dims p + axis]
  std::vector<std::size_t> point_begin;  // bins.count() + 1 offsets into the sorted arrays
  std::vector<std::size_t> slab_begin;   // K + 1 bin indices: slab k = bins [slab_begin[k], slab_begin[k+1])
};


// Sorts `pts` (folded by `fold`) for a width-`w` kernel on grid `g` with `threads` threads.
SortedPoints sort_points(const FractionalPoints& pts, int fold, const GridShape& g, int w,
                         int threads);

}  // namespace jampack::fast::nufft
