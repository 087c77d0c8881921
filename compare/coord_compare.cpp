#include "compare/coord_compare.hpp"

#include <fmt/format.h>

#include <chrono>

#include "compare/test_configurations.hpp"
#include "core/errors.hpp"
#include "fast/rdf.hpp"
#include "fast/window_counts.hpp"
#include "reference/rdf.hpp"
#include "reference/window_counts.hpp"

namespace jampack::compare {

CoordComparison compare_window_counts(const Box& box, const Particles& p, const WindowCounts& fast,
                                      const std::vector<std::size_t>& queries, int threads) {
  const WindowCounts ref = reference::window_counts_of(box, p, fast.radius, queries, threads);
  CoordComparison c;
  c.queries = queries.size();
  for (std::size_t k = 0; k < fast.radius.size(); ++k)
    for (std::size_t q = 0; q < queries.size(); ++q) {
      const std::uint32_t a = ref.count[k][q], b = fast.count[k][queries[q]];
      if (a == b) continue;
      if (c.mismatches++ == 0)
        c.first_mismatch = fmt::format("particle {} (id {}), window radius {}: reference {} fast {}", queries[q],
                                       p.id.empty() ? 0 : p.id[queries[q]], fast.radius[k], a, b);
    }
  return c;
}

CoordComparison check_window_counts(const Box& box, const Particles& p, const WindowCounts& fast,
                                    std::size_t samples, int threads) {
  std::vector<std::size_t> queries;
  const std::size_t n = p.size();
  if (n <= samples) {
    for (std::size_t i = 0; i < n; ++i) queries.push_back(i);
  } else {
    for (std::size_t k = 0; k < samples; ++k) queries.push_back(k * n / samples + (n / samples) / 2);
  }
  const CoordComparison c = compare_window_counts(box, p, fast, queries, threads);
  if (c.mismatches > 0)
    throw CheckFailed(fmt::format("window counts: the fast kernel differs from the reference for {} of {} "
                                  "sampled (particle, window) counts; first: {}",
                                  c.mismatches, c.queries * fast.radius.size(), c.first_mismatch));
  return c;
}

std::vector<CoordSuiteRow> coord_suite(int threads) {
  struct Case {
    std::string name;
    Snapshot s;
    std::vector<double> radii;
    double cell = 0;
  };
  std::vector<Case> cases;
  // Random centres, a cube and the most tilted legal box (tilts at half the edges).
  const Box cube = Box::from_lammps(0, 12, 0, 12, 0, 12);
  cases.push_back({"random, cube 12^3", random_configuration(2000, cube, 3), {1.0, 2.5, 4.0, 5.9}});
  const Box tilted = Box::from_lammps(0, 14, 0, 13, 0, 15, 7, -7, 6.5);
  cases.push_back({"random, tilts xy xz yz at +-1/2", random_configuration(2400, tilted, 4), {1.5, 3.0, 4.5}});
  // The same with cells below the mean spacing (many rows, most cells in bulk, empty cells).
  cases.push_back({"random, cube 12^3, cells of 0.7", random_configuration(2000, cube, 3), {1.0, 2.5, 4.0, 5.9}, 0.7});
  cases.push_back({"random, tilts at +-1/2, cells of 0.8", random_configuration(2400, tilted, 4), {1.5, 3.0, 4.5}, 0.8});
  // Crystals: sites on cell faces (a grid of edge a/2 puts every site on a face) and shells on
  // the window surface (radius = a shell distance exactly: |r| < R excludes it in both).
  const Snapshot sc = simple_cubic(10, 1.0);
  cases.push_back({"simple cubic 10^3, shells on the surface", sc, {1.0, std::sqrt(2.0), std::sqrt(3.0), 2.0, 3.0, 4.5}, 0.5});
  const Snapshot f = fcc(7, 1.0);
  cases.push_back({"fcc 7^3 cells, shells on the surface", f, {std::sqrt(0.5), 1.0, std::sqrt(1.5), std::sqrt(2.0), 2.5, 3.4}, 0.25});
  cases.push_back({"fcc re-expressed in a tilted cell", retilt(f, 1, -1, 1), {std::sqrt(0.5), 1.0, 1.4}, 0.0});
  std::vector<CoordSuiteRow> rows;
  for (const Case& c : cases) {
    CoordSuiteRow row;
    row.name = c.name;
    row.particles = c.s.particles.size();
    row.radii = c.radii;
    check_window_radii(c.s.box, c.s.periodic, c.radii, c.name);
    const auto t0 = std::chrono::steady_clock::now();
    const WindowCounts ref = reference::window_counts(c.s.box, c.s.particles, c.radii, threads);
    const auto t1 = std::chrono::steady_clock::now();
    const WindowCounts fast = fast::window_counts(c.s.box, c.s.particles, c.radii, threads, c.cell);
    const auto t2 = std::chrono::steady_clock::now();
    row.reference_seconds = std::chrono::duration<double>(t1 - t0).count();
    row.fast_seconds = std::chrono::duration<double>(t2 - t1).count();
    for (std::size_t k = 0; k < c.radii.size(); ++k)
      for (std::size_t i = 0; i < row.particles; ++i) row.mismatches += ref.count[k][i] != fast.count[k][i];
    rows.push_back(row);
  }
  return rows;
}

std::size_t check_pair_histogram(const Box& box, const Particles& p, double dr, std::size_t n_bins,
                                 std::size_t sample, int threads) {
  Particles subset;
  const Particles* used = &p;
  if (p.size() > sample) {
    subset.resize(sample);
    for (std::size_t k = 0; k < sample; ++k) {
      const std::size_t i = k * p.size() / sample;
      subset.id[k] = p.id[i];
      for (int a = 0; a < 3; ++a) subset.position[3 * k + a] = p.position[3 * i + a];
    }
    used = &subset;
  }
  const PairHistogram ref = reference::pair_histogram(box, *used, dr, n_bins, threads);
  const PairHistogram fast = fast::pair_histogram(box, *used, dr, n_bins, threads);
  for (std::size_t k = 0; k < n_bins; ++k)
    if (ref.pairs[k] != fast.pairs[k])
      throw CheckFailed(fmt::format("pair histogram: the fast kernel differs from the reference on {} particles: "
                                    "bin {} ([{}, {})): reference {} pairs, fast {}",
                                    used->size(), k, k * dr, (k + 1) * dr, ref.pairs[k], fast.pairs[k]));
  return used->size();
}

}  // namespace jampack::compare
