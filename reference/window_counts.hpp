// Reference window counts: every pair, O(N^2) (or O(Q N) for Q query particles), each decided by
// WindowSeparation (core/window_counts.hpp). Written to be read against the definition
// n_i(R) = #{ j != i : |r_ij| < R }; all radii in one pass over the pairs.
//
// Twin: fast/window_counts.hpp. Gate: compare/coord_compare.hpp.
#pragma once
#include <cstddef>
#include <vector>

#include "core/particles.hpp"
#include "core/window_counts.hpp"

namespace jampack::reference {

// Counts for every particle. The radii must be legal (check_window_radii).
WindowCounts window_counts(const Box& box, const Particles& particles, const std::vector<double>& radii,
                           int threads = 0);

// Counts for the particles `queries` only (indices into particles; count[k][q] for queries[q]),
// against all N: the gate's audit of the fast counts on a large packing.
WindowCounts window_counts_of(const Box& box, const Particles& particles,
                              const std::vector<double>& radii, const std::vector<std::size_t>& queries,
                              int threads = 0);

}  // namespace jampack::reference
