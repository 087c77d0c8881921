// Spreading micro-benchmark: the fast S(q) pass repeated in one process on the same points, so the
// sort / spread / FFT times of fast::structure_factor can be compared between builds without the
// file reading and process start-up of `jampack sq` (run-to-run noise on a shared VM is +-30 %:
// compare medians of alternating runs). Not a test: it times, it asserts nothing.
//
//   bench_spread INPUT QMAX TOL UPSAMPLING THREADS REPEATS      (UPSAMPLING 0 = automatic)
//
// Prints the plan (kernel width, grid) and the median and minimum of each phase, the spreading
// rate (N points per pass) / t_spread per thread, from the median and from the fastest repeat (the
// VM of BENCHMARKS.md alternates between slow and fast phases; the best repeat is its fast phase),
// and the median sort + spread rate, the quantity FINUFFT's spreader benchmark reports.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

#include "core/io/snapshot_io.hpp"
#include "core/qvectors.hpp"
#include "fast/structure_factor.hpp"

using namespace jampack;

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double minimum(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: bench_spread INPUT QMAX TOL UPSAMPLING THREADS REPEATS\n");
    return 2;
  }
  try {
    const Snapshot s = io::read_snapshot(argv[1]);
    const double q_max = std::atof(argv[2]);
    fast::SqOptions o;
    o.tol = std::atof(argv[3]);
    o.upsampling = std::atof(argv[4]);
    o.threads = std::atoi(argv[5]);
    const int repeats = std::max(1, std::atoi(argv[6]));
    const FractionalPoints pts = fractional_points(s.box, s.particles);
    const QVectorSet set = half_space_vectors(s.box, q_max);
    std::vector<double> sort, spread, fft, sort_spread;
    fast::SqReport rep;
    for (int r = 0; r < repeats; ++r) {
      fast::structure_factor(pts, set, o, &rep);
      sort.push_back(rep.seconds_sort);
      spread.push_back(rep.seconds_spread);
      fft.push_back(rep.seconds_fft);
      sort_spread.push_back(rep.seconds_sort + rep.seconds_spread);
    }
    const double n = static_cast<double>(pts.size());
    const int threads = std::max(1, o.threads);
    std::printf("N = %.0f, w = %d, degree = %d, sigma = %g, grid %ldx%ldx%ld, passes %d, threads %d, repeats %d\n",
                n, rep.kernel.width, rep.kernel_degree, rep.kernel.upsampling, rep.grid[0], rep.grid[1],
                rep.grid[2], rep.passes, o.threads, repeats);
    std::printf("median s: sort %.4f spread %.4f fft %.4f | min s: sort %.4f spread %.4f fft %.4f\n",
                median(sort), median(spread), median(fft), minimum(sort), minimum(spread),
                minimum(fft));
    // Points spread: N per pass (a coherent input takes a second pass with a larger S bound).
    const double all_points = n * rep.passes, spread_points = all_points / threads;
    std::printf("spreading rate (median) %.3g points/s/thread, best of %d %.3g\n",
                spread_points / median(spread), repeats, spread_points / minimum(spread));
    // Sort + spread is what FINUFFT's perftest/spreadtestnd reports ("setpts + exec", spreading
    // only): the figure to set beside its published rates (BENCHMARKS.md, 2026-12-17, 03bf194).
    const double sort_spread_rate = all_points / median(sort_spread);
    std::printf("sort + spread rate (median) %.3g points/s in all, %.3g points/s/thread\n",
                sort_spread_rate, sort_spread_rate / threads);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_spread: %s\n", e.what());
    return 2;
  }
  return 0;
}
