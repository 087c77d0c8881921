// The radial distribution function as a compute object:
//   g(r_k) = pair_count_k / (N (N-1)/2 * shell volume_k / V)
// for bins [r_k - dr/2, r_k + dr/2) with centres r_k = (k + 1/2) dr, k < n_bins, over unordered
// pairs at their minimum image (core/rdf.hpp). r_max (default min(10, 0.49 of the box's smallest
// perpendicular width)) must stay below half that width, where the minimum image is unique.
// Method::fast is the cell-list histogram (fast/rdf.hpp), gated: the reference must give the
// identical histogram on `check` particles (compare/coord_compare.hpp, CheckFailed otherwise).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/method.hpp"
#include "core/particles.hpp"
#include "core/rdf.hpp"

namespace jampack::analysis {

struct RdfParams {
  double r_max = 0;             // largest distance (length); 0: the default above
  double dr = 0;                // bin width (length); 0: r_max / 500
  Method method = Method::fast;
  int threads = 0;              // OpenMP threads; 0: all
  std::size_t check = 4000;     // fast: particles of the gate's sample (0: no gate)
  std::string check_name = "check";  // how the gate's line names `check` (the CLI: "--check")
};

struct RdfResult {
  std::vector<double> r;        // bin centres
  std::vector<double> g;
  PairHistogram histogram;      // .pairs: unordered pairs per bin
  double dr = 0, r_max = 0;     // as used; r_max = n_bins dr
  std::size_t n = 0;            // particles
  double volume = 0;            // of the box
  std::string gate;             // what checked the histogram, one sentence
  double seconds_histogram = 0;
};

class RDF {
 public:
  explicit RDF(RdfParams params);
  const RdfParams& params() const { return params_; }
  RdfResult compute(const Snapshot& snapshot, const std::string& source) const;

 private:
  RdfParams params_;
};

}  // namespace jampack::analysis
