// Coordination in spherical windows as a compute object: for each particle i the number
//   n_W(i) = #{ j != i : |r_ij| < W sigma / 2 }   (minimum image; z open for a bed)
// (plus one with count_self), exact integers, and the field c_W = n_W / (phi W^3), normalised by
// what a uniform density phi would put in the window: (phi / v_1) (pi/6)(W sigma)^3 with
// v_1 = (pi/6) sigma^3. sigma is the mean diameter unless given; phi that of the packing (the box
// volume), or of the slab's centres (z0 <= z < z1, lateral area times z1 - z0), unless given.
// Method::fast counts with cell rows (fast/window_counts.hpp) and is gated: the reference recounts
// `check` particles and must give the same integers (compare/coord_compare.hpp, CheckFailed
// otherwise). Per W the result carries the mean, standard deviation and fraction outside 1 +- 0.01
// of c over the rows (the particles of the slab, or all).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/method.hpp"
#include "core/particles.hpp"
#include "core/window_counts.hpp"

namespace jampack::analysis {

struct CoordinationParams {
  std::vector<double> W{8, 16, 32};  // window diameters in units of sigma, each > 0, distinct
  double sigma = 0;                  // the diameter unit (length); 0: the mean diameter
  double phi = 0;                    // the normalisation's packing fraction in (0, 1]; 0: measured
  bool count_self = false;           // count the centre itself in n_W
  std::optional<std::pair<double, double>> slab;  // rows: centres with z0 <= z < z1 only
  std::string slab_label;            // how messages write the slab (empty: "z0:z1" in full)
  Method method = Method::fast;
  int threads = 0;                   // OpenMP threads; 0: all
  std::size_t check = 256;           // fast: particles the reference recounts (0: no gate)
  std::string check_name = "check";  // how the gate's line names `check` (the CLI: "--check")
};

struct WindowStatistics {
  double mean = 0, standard_deviation = 0, fraction_outside = 0;  // of c over the rows; outside 1 +- 0.01
};

struct CoordinationResult {
  double sigma = 0, phi = 0;         // as used
  bool open_z = false;               // the box is open in z (a bed), counted in box_for_open_z
  std::vector<std::size_t> rows;     // indices of the particles the field is given for
  WindowCounts counts;               // count[k][i] over every particle i (the centre not included)
  std::vector<std::vector<double>> c;              // c[k][r] for row r (count_self included)
  std::vector<WindowStatistics> statistics;        // per W
  std::string gate;                  // what checked the counts, one sentence
  double seconds_count = 0, seconds_check = 0;
  // n_W of row r, window k, as written (count_self included).
  std::uint32_t n(std::size_t k, std::size_t r) const { return counts.count[k][rows[r]] + (self ? 1u : 0u); }
  bool self = false;
};

class Coordination {
 public:
  explicit Coordination(CoordinationParams params);
  const CoordinationParams& params() const { return params_; }
  // `source` names the input in messages.
  CoordinationResult compute(const Snapshot& snapshot, const std::string& source) const;

 private:
  CoordinationParams params_;
};

// The rows' particles of `snapshot` (ids, types, positions, radii, its box and step) with per W the
// properties n_W<W> (integer) and c_W<W>, W written as its shortest exact text ("8", "16.5"): what
// `jampack coord -o OUT.xyz / OUT.h5` writes for OVITO.
Snapshot coordination_snapshot(const Snapshot& snapshot, const CoordinationResult& result, const std::vector<double>& W);

}  // namespace jampack::analysis
