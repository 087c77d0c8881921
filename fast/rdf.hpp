// Fast pair-distance histogram (definition: core/rdf.hpp): the particles sorted into cells of edge
// >= r_max / 3 (fast/cell_grid.hpp); each particle meets, row of cells by row, the runs of cells
// that lower bounds on the distance do not rule out, over half of the neighbourhood (each unordered
// pair of cells once: rows (d1, d2) after its own, the cells after its own in its row, the
// particles after it in its cell), each run at its own periodic image (unwrapped index), so that
// no image is visited twice. The distance is WindowSeparation's (squared_upper: the same bits as
// the reference's for the upper-triangular cell matrix of every Box) at the shift of that image,
// which for the one image within r_max is the reference's; a pair met as (j, i) instead of (i, j)
// gives the same bits (negation is exact). OpenMP over cells, per-thread integer histograms
// summed: the same result for any thread count.
//
// Twin: reference/rdf.hpp. Gate: compare/coord_compare.hpp (check_pair_histogram).
#pragma once
#include "core/particles.hpp"
#include "core/rdf.hpp"

namespace jampack::fast {

PairHistogram pair_histogram(const Box& box, const Particles& particles, double dr, std::size_t n_bins,
                             int threads = 0);

}  // namespace jampack::fast
