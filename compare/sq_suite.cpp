#include "compare/sq_suite.hpp"

#include "compare/test_configurations.hpp"

namespace jampack::compare {
namespace {

SqCase make_case(std::string name, const Snapshot& s, double q_max, int dims = 3, int fold = 1,
                 double z0 = 0, double z1 = 0) {
  return {std::move(name), fractional_points(s.box, s.particles, dims, z0, z1),
          half_space_vectors(s.box, q_max, dims, fold)};
}

}  // namespace

std::vector<SqCase> standard_sq_cases() {
  std::vector<SqCase> cases;
  // Uniform random points, cubic box at the density of a jammed packing (rho ~ 1.2).
  cases.push_back(make_case("random cubic N=3000",
                            random_configuration(3000, Box::from_lammps(0, 13.6, 0, 13.6, 0, 13.6), 1),
                            8.0));
  // The largest tilts LAMMPS allows, a non-zero origin, particles across every boundary.
  cases.push_back(make_case(
      "random max tilt N=2000",
      random_configuration(2000, Box::from_lammps(-3, 9, 1, 12, -7, 4, 6.0, -6.0, 5.5), 2), 8.0));
  // Simple cubic 8^3, spacing 1: S = N on multiples of 2 pi, 0 elsewhere.
  cases.push_back(make_case("simple cubic 8^3", simple_cubic(8, 1.0, {0.1, 0.2, 0.3}), 14.0));
  // 150 random points replicated 2x3x2 in a tilted cell: S = 12 S0 on the coarse lattice.
  {
    const Snapshot base =
        random_configuration(150, Box::from_lammps(0, 5, 0, 5, 0, 5, 1.0, -2.0, 0.5), 3);
    cases.push_back(make_case("replicated 2x3x2 tilted", replicate(base, 2, 3, 2), 7.0));
  }
  // A crystal re-expressed in a tilted cell (H' = H U, U unimodular): the same point set.
  cases.push_back(make_case("simple cubic 6^3 re-tilted", retilt(simple_cubic(6, 1.0), 1, -1, 1),
                            10.0));
  // 2D, q_z = 0: the slab 2 <= z < 8 of a bed 10 high on a tilted in-plane cell.
  cases.push_back(make_case("2D slab of a bed", random_bed(4000, 20, 18, 5, 10, 4), 6.0, 2, 1,
                            2.0, 8.0));
  // Folding by 3: q = 3 (h,k,l) b up to |q| = 24 on a 3x smaller grid.
  cases.push_back(make_case("folded x3 N=2000",
                            random_configuration(2000, Box::from_lammps(0, 12, 0, 11, 0, 13, 2, 1, -3), 5),
                            24.0, 3, 3));
  return cases;
}

}  // namespace jampack::compare
