// The radial distribution function of a periodic packing: the histogram of pair distances
// |r_ij| (minimum image, each unordered pair once) in bins [k dr, (k+1) dr), k < n_bins, and
//   g(r_k) = P_k / ( N (N-1)/2 * (4 pi / 3) ((k+1)^3 - k^3) dr^3 / V ),
// the pair count over its ideal-gas expectation for the whole box. r_max = n_bins dr must be below
// half the smallest perpendicular width (check_window_radii): then each pair has at most one image
// within r_max, found by WindowSeparation (core/window_counts.hpp) in both kernels, and the bin of
// a distance is floor(sqrt(r^2) / dr) in both (correctly rounded operations, no FMA contraction):
// the reference (reference/rdf.hpp) and the fast kernel (fast/rdf.hpp) give identical histograms.
#pragma once
#include <cstdint>
#include <vector>

#include "core/box.hpp"

namespace jampack {

struct PairHistogram {
  double dr = 0;
  std::vector<std::uint64_t> pairs;  // unordered pairs per bin
};

// g of each bin (see above) for N particles in `box`.
std::vector<double> radial_distribution(const PairHistogram& h, std::size_t n, const Box& box);

}  // namespace jampack
