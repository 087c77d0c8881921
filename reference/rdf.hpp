// Reference pair-distance histogram: every unordered pair, O(N^2), its distance from
// WindowSeparation and its bin floor(sqrt(r^2) / dr) (core/rdf.hpp).
//
// Twin: fast/rdf.hpp. Gate: compare/rdf_compare.hpp.
#pragma once
#include "core/particles.hpp"
#include "core/rdf.hpp"

namespace jampack::reference {

// n_bins bins of width dr; n_bins dr must be a legal window radius (check_window_radii).
PairHistogram pair_histogram(const Box& box, const Particles& particles, double dr, std::size_t n_bins,
                             int threads = 0);

}  // namespace jampack::reference
