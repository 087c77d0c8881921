// The gates of the pair-distance kernels. Window counts: fast (fast/window_counts.hpp) and reference
// (reference/window_counts.hpp) counts must be the same integers.
//   * check_window_counts: before `jampack coord` writes fast counts of a packing, the reference
//     recounts a sample of its particles against all N (O(samples N)); any difference is a
//     CheckFailed (exit 5) naming the particle, the radius and both counts.
//   * coord_suite: every particle of configurations chosen to break a cell scheme (random
//     centres in a cube and in the most tilted legal box, simple-cubic and FCC crystals whose
//     sites sit exactly on cell faces and whose shells fall exactly on the window surface, the
//     same crystals re-expressed in tilted cells, radii up to 0.49 of the smallest width), both
//     kernels in full; `jampack compare coord` and tests/test_coord.cpp.
#pragma once
#include <string>
#include <vector>

#include "core/particles.hpp"
#include "core/window_counts.hpp"

namespace jampack::compare {

struct CoordComparison {
  std::size_t queries = 0, mismatches = 0;
  std::string first_mismatch;  // empty when all agree
};

// The reference counts of `queries` against fast's counts of the same particles.
CoordComparison compare_window_counts(const Box& box, const Particles& particles, const WindowCounts& fast,
                                      const std::vector<std::size_t>& queries, int threads);

// The gate: `samples` particles evenly spaced in the input order (all when N <= samples);
// throws CheckFailed on any difference.
CoordComparison check_window_counts(const Box& box, const Particles& particles, const WindowCounts& fast,
                                    std::size_t samples, int threads);

struct CoordSuiteRow {
  std::string name;
  std::size_t particles = 0;
  std::vector<double> radii;
  std::size_t mismatches = 0;
  double reference_seconds = 0, fast_seconds = 0;
};
std::vector<CoordSuiteRow> coord_suite(int threads);

// The gate of the pair-distance histogram (fast/rdf.hpp against reference/rdf.hpp): both kernels
// on the packing itself when N <= sample, else on `sample` of its particles (evenly spaced in the
// input order) in the same box; the histograms must be identical (CheckFailed otherwise, naming
// the first bin that differs). Returns the number of particles compared.
std::size_t check_pair_histogram(const Box& box, const Particles& particles, double dr, std::size_t n_bins,
                                 std::size_t sample, int threads);

}  // namespace jampack::compare
