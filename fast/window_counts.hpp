// Fast exact window counts (the definition and the pair test: core/window_counts.hpp): a cell
// grid in fractional coordinates (triclinic), the particles sorted by cell so that each row of
// cells along a is one contiguous range, and per particle and radius:
//   * rows (b, c) of cells within the sphere's extent +-R/w_k along b and c;
//   * in each row, the cells wholly inside the sphere: those whose four corner lines (the row's
//     edges, lines along a) lie inside over the cell's length, from one quadratic per corner line
//     (shared by the four rows that meet there), with R shrunk by a margin far above rounding.
//     A convex sphere holds a cell iff it holds its 8 corners; their particles are added in bulk
//     by the difference of two cell starts (the prefix sums of the sorted order);
//   * the other cells the sphere can reach (the row's axis within R + the cross-section's radius,
//     plus the margin): each particle tested first in single precision on box-frame positions
//     (12 bytes a candidate), inside or outside for certain beyond a band around R that bounds
//     the float rounding, and in the band with WindowSeparation (squared_upper, the same bits) at
//     the shift of the image visited, which for the one image that can be inside is the
//     reference's own shift. So every decision is the reference's.
// Work per particle ~ (2R/c)^2 rows plus ~ rho 4 pi R^2 c boundary tests instead of rho 4/3 pi R^3
// pair tests. A row costs some hundred operations (its quadratics, square roots, floors), a
// boundary test a few (one single-precision vector loop over the row's particles, structure of arrays), so
// the cost is least for cells of a few mean spacings, whatever R: the default is 5. OpenMP over
// particles (independent; counts are integers: any thread count gives the same result). All radii
// in one pass over the particles.
//
// Twin: reference/window_counts.hpp. Gate: compare/coord_compare.hpp.
#pragma once
#include <vector>

#include "core/particles.hpp"
#include "core/window_counts.hpp"

namespace jampack::fast {

// Counts for every particle (count[k][i] in the input order). The radii must be legal
// (check_window_radii). cell_size: the grid's edge (length); 0 = 5 mean spacings.
WindowCounts window_counts(const Box& box, const Particles& particles, const std::vector<double>& radii,
                           int threads = 0, double cell_size = 0);

}  // namespace jampack::fast
