// Fast pair-distance histogram (definition: core/rdf.hpp): the particles sorted into cells of edge
// >= r_max in every perpendicular width (fast/cell_grid.hpp); each particle meets the particles of
// the 27 cells around its own, each cell visited at its own image (unwrapped index), so that a
// small grid (2 cells along an axis) visits no image twice; the pair's distance from
// WindowSeparation at the shift of that image, which for the one image within r_max is the
// reference's. Ordered pairs (i, j) and (j, i) give the same bits (negation is exact), so the
// ordered histogram is exactly twice the reference's. OpenMP over particles, per-thread integer
// histograms summed: the same result for any thread count.
//
// Twin: reference/rdf.hpp. Gate: compare/rdf_compare.hpp.
#pragma once
#include "core/particles.hpp"
#include "core/rdf.hpp"

namespace jampack::fast {

PairHistogram pair_histogram(const Box& box, const Particles& particles, double dr, std::size_t n_bins,
                             int threads = 0);

}  // namespace jampack::fast
