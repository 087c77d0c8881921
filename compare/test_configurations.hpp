// Configurations with known structure, shared by the compare gate, the tests and the benchmarks.
// All are deterministic functions of their arguments (fixed-seed std::mt19937_64).
#pragma once
#include <cstdint>

#include "core/particles.hpp"

namespace jampack::compare {

// n uniformly random points in `box` (radius 0.5 each).
Snapshot random_configuration(std::size_t n, const Box& box, std::uint64_t seed);

// A simple-cubic crystal of m^3 sites with spacing a, filling the cubic box [0, m a)^3 (sites at
// (i + 1/2) a, radius a/2), optionally shifted by `offset`.
Snapshot simple_cubic(int m, double a, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

// A face-centred cubic crystal of m^3 cubic cells of edge a in the box [0, m a)^3: sites at the
// cell corners and face centres, radius a sqrt(2) / 4 (touching spheres, phi = pi / (3 sqrt 2)).
Snapshot fcc(int m, double a);

// Copies of `base` at every lattice shift i a + j b + k c, i < m1, j < m2, k < m3, in a box with
// edges m1 a, m2 b, m3 c (LAMMPS `replicate`). Ids are renumbered 1..N.
Snapshot replicate(const Snapshot& base, int m1, int m2, int m3);

// The same physical crystal expressed in a tilted cell: the lattice H' = H U with U unimodular
// (integer, det 1) so the periodic point set is identical; returns the snapshot with positions
// re-wrapped into the new cell. The new cell must be upper triangular, so U is
// [[1, p, q], [0, 1, r], [0, 0, 1]] (tilts xy += p lx, xz += q lx, yz += r ly).
Snapshot retilt(const Snapshot& s, int p, int q, int r);

// A wall-bounded bed for the 2D (q_z = 0) variant: n points random in x, y over a periodic
// in-plane cell (lx, ly, tilt xy), z in [0, height).
Snapshot random_bed(std::size_t n, double lx, double ly, double xy, double height,
                    std::uint64_t seed);

}  // namespace jampack::compare
