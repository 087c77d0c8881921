// Builds the inputs of the S(q) benchmark (compare/bench/bench_sq.sh) as H5MD files:
//   make_sq_input random N OUT.h5            N uniform random points, cubic box, rho = 1.2
//   make_sq_input replicate IN M1 M2 M3 OUT  IN (any format) replicated M1 x M2 x M3 times
// Deterministic (fixed seeds), so a benchmark can be rerun on the same bytes.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "compare/test_configurations.hpp"
#include "core/io/snapshot_io.hpp"

using namespace jampack;

int main(int argc, char** argv) {
  try {
    const std::string kind = argc > 1 ? argv[1] : "";
    Snapshot s;
    std::string out;
    if (kind == "random" && argc == 4) {
      const std::size_t n = static_cast<std::size_t>(std::atof(argv[2]));
      const double L = std::cbrt(n / 1.2);
      s = compare::random_configuration(n, Box::from_lammps(0, L, 0, L, 0, L), 20261214);
      out = argv[3];
    } else if (kind == "replicate" && argc == 7) {
      s = compare::replicate(io::read_snapshot(argv[2]), std::atoi(argv[3]), std::atoi(argv[4]),
                             std::atoi(argv[5]));
      out = argv[6];
    } else {
      std::fprintf(stderr,
                   "usage: make_sq_input random N OUT.h5 | replicate IN M1 M2 M3 OUT.h5\n");
      return 2;
    }
    io::write_snapshot(out, s, Provenance::from_command_line(argc, argv));
    std::printf("%s: N = %zu, box %.6g x %.6g x %.6g\n", out.c_str(), s.particles.size(),
                s.box.lx(), s.box.ly(), s.box.lz());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_sq_input: %s\n", e.what());
    return 2;
  }
  return 0;
}
