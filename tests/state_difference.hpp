// Two engines' ends of the same run compared: the largest position and box differences, for the
// LAMMPS oracles of the protocol stages (tests/test_run.cpp, tests/test_stop_rule.cpp).
#pragma once
#include <algorithm>
#include <cstdint>
#include <map>

#include <boost/test/unit_test.hpp>

#include "core/io/snapshot_io.hpp"
#include "core/particles.hpp"
#include "tests/fixtures.hpp"

namespace jampack::testing {

// Largest |r_jampack - r_lammps| over the particles (minimum image in the LAMMPS box), and the
// largest box-matrix difference relative to the largest entry.
struct StateDifference {
  double box = 0, position = 0;
};
inline StateDifference compare_states(const Snapshot& a, const Snapshot& b) {
  StateDifference d;
  d.box = (a.box.matrix() - b.box.matrix()).cwiseAbs().maxCoeff() / a.box.matrix().cwiseAbs().maxCoeff();
  d.box = std::max(d.box, (a.box.origin() - b.box.origin()).cwiseAbs().maxCoeff() / a.box.matrix().cwiseAbs().maxCoeff());
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < b.particles.size(); ++i) index[b.particles.id[i]] = i;
  BOOST_REQUIRE_EQUAL(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    const std::size_t j = index.at(a.particles.id[i]);
    const Eigen::Vector3d r(a.particles.position[3 * i] - b.particles.position[3 * j],
                            a.particles.position[3 * i + 1] - b.particles.position[3 * j + 1],
                            a.particles.position[3 * i + 2] - b.particles.position[3 * j + 2]);
    d.position = std::max(d.position, a.box.minimum_image(r).cwiseAbs().maxCoeff());
  }
  return d;
}

// The end of a case in LAMMPS: `jampack export lammps CASE DECK`, then lmp on it in DECK (one
// rank); its write_data.
inline Snapshot lammps_end_of(const std::string& case_file, const std::string& deck) {
  const auto e = run_jampack("export lammps " + case_file + " " + deck);
  BOOST_REQUIRE_MESSAGE(e.status == 0, e.output);
  const auto l = run_shell("cd '" + deck + "' && lmp -in in.lammps -log log.lammps -screen none");
  BOOST_REQUIRE_MESSAGE(l.status == 0, "lmp failed: " << l.output << read_bytes(deck + "/log.lammps"));
  return io::read_snapshot(deck + "/final.data");
}

}  // namespace jampack::testing
