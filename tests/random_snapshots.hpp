// Random snapshots for the file-format suites (tests/io_fixtures.hpp) and the fuzzers' seed
// corpora (tests/fuzz/make_seeds.cpp, which links no Boost): LAMMPS-legal triclinic boxes with
// large tilts, polydisperse spheres with shuffled ids, and the same particles written as a LAMMPS
// dump's scaled, unwrapped and scaled-unwrapped columns.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "core/io/lammps_box.hpp"
#include "core/io/snapshot_io.hpp"

namespace jampack::testing {

// A box as a LAMMPS dump states it: bounding bounds and, if tilted, large legal tilts (|xy| up to
// 0.49 lx). Read the way LAMMPS readers read it, every format states it exactly (lammps_box.hpp).
inline Box random_lammps_box(std::mt19937_64& rng, bool tilted = true) {
  std::uniform_real_distribution<double> u(0, 1);
  const double lx = 8 + 4 * u(rng), ly = 8 + 4 * u(rng), lz = 8 + 4 * u(rng);
  const double xy = tilted ? 0.49 * lx * (2 * u(rng) - 1) : 0,
               xz = tilted ? 0.49 * lx * (2 * u(rng) - 1) : 0,
               yz = tilted ? 0.49 * ly * (2 * u(rng) - 1) : 0;
  const double xlo = -20 + 40 * u(rng), ylo = -20 + 40 * u(rng), zlo = -20 + 40 * u(rng);
  const io::BoundingShift s = io::bounding_shift(xy, xz, yz);
  const std::array<double, 6> bound{xlo + s.xlo, xlo + lx + s.xhi, ylo + s.ylo, ylo + ly + s.yhi,
                                    zlo,         zlo + lz};
  const std::array<double, 6> b = io::bounds_from_bounding(bound, xy, xz, yz);
  return Box::from_lammps(b[0], b[1], b[2], b[3], b[4], b[5], xy, xz, yz);
}

// n polydisperse spheres (radius 0.4-0.6, density 1.9 +- 0.1, types 1-3) with ids a shuffled
// sample of 1..3n, uniform in the box, z not periodic; with `full` also image flags (~3 periods),
// velocities (~1e-3) and spins (~1e-2).
inline Snapshot random_snapshot(std::size_t n, unsigned seed, bool full = true, bool tilted = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  Snapshot s;
  s.box = random_lammps_box(rng, tilted);
  s.step = 123456789012;
  s.time = 3703.7037037037035 * u(rng);
  s.periodic = {true, true, false};
  Particles& p = s.particles;
  p.resize(n);
  std::vector<std::int64_t> ids(3 * n);
  std::iota(ids.begin(), ids.end(), 1);
  std::shuffle(ids.begin(), ids.end(), rng);
  for (std::size_t i = 0; i < n; ++i) {
    p.id[i] = ids[i];
    p.type[i] = 1 + static_cast<int>(3 * u(rng));
    const Eigen::Vector3d r = s.box.to_cartesian(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    for (int k = 0; k < 3; ++k) p.position[3 * i + k] = r(k);
    p.radius.push_back(0.4 + 0.2 * u(rng));
    p.density.push_back(1.9 + 0.1 * g(rng));
    if (!full) continue;
    for (int k = 0; k < 3; ++k) {
      p.image.push_back(static_cast<int>(std::lround(3 * g(rng))));
      p.velocity.push_back(1e-3 * g(rng));
      p.omega.push_back(1e-2 * g(rng));
    }
  }
  return s;
}

// The particles of s (with image flags) as the rows of three dumps that state positions other
// ways: `xs ys zs id type ix iy iz` (scaled), `type zu id mass yu xu c_contacts` (unwrapped,
// shuffled columns, extra columns), `id xsu ysu zsu` (scaled unwrapped); with the box's bounding
// bounds and ITEM line (pp pp ff).
struct DumpColumnVariants {
  std::string bounds, box_item = "ITEM: BOX BOUNDS xy xz yz pp pp ff";
  std::vector<std::string> scaled, unwrapped, scaled_unwrapped;
};
inline DumpColumnVariants dump_column_variants(const Snapshot& s) {
  DumpColumnVariants d;
  const Particles& p = s.particles;
  const Eigen::Matrix3d& H = s.box.matrix();
  const std::array<double, 6> b = io::dump_bounding_bounds(s.box);
  d.bounds = fmt::format("{} {} {}\n{} {} {}\n{} {} {}\n", b[0], b[1], s.box.xy(), b[2], b[3],
                         s.box.xz(), b[4], b[5], s.box.yz());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d r(&p.position[3 * i]);
    const Eigen::Vector3d n(p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]);
    const Eigen::Vector3d sc = s.box.to_fractional(r), uw = r + H * n;
    d.scaled.push_back(fmt::format("{} {} {} {} {} {} {} {}", sc(0), sc(1), sc(2), p.id[i], p.type[i],
                                   p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]));
    d.unwrapped.push_back(fmt::format("{} {} {} 1.0 {} {} 7", p.type[i], uw(2), p.id[i], uw(1), uw(0)));
    d.scaled_unwrapped.push_back(
        fmt::format("{} {} {} {}", p.id[i], sc(0) + n(0), sc(1) + n(1), sc(2) + n(2)));
  }
  return d;
}

}  // namespace jampack::testing
