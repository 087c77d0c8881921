// What one OpenMP parallel region costs on this machine (BENCHMARKS.md, "2026-12-25: OpenMP regions
// at small N"): 10^5 empty regions with a false if clause, with one thread and with two, a barrier
// of two threads, and steady_clock::now() for scale. libgomp makes a futex system call at every
// region, even one that runs on the calling thread alone (`strace -c` shows one per region).
//   g++ -O2 -fopenmp compare/bench/omp_region_cost.cpp -o /tmp/omp_region_cost && /tmp/omp_region_cost
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <initializer_list>

namespace {
using Clock = std::chrono::steady_clock;
double ns_per(Clock::time_point t0, long count) {
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / static_cast<double>(count);
}
}  // namespace

int main(int argc, char**) {
  const long reps = 100000;
  volatile bool parallel = argc > 99;  // false, and the compiler cannot know it
  long sink = 0;
  auto t0 = Clock::now();
  for (long i = 0; i < 10 * reps; ++i) sink += Clock::now().time_since_epoch().count() & 1;
  std::printf("steady_clock::now()          %8.1f ns\n", ns_per(t0, 10 * reps));
  t0 = Clock::now();
  for (long i = 0; i < reps; ++i) {
#pragma omp parallel if (parallel)
    sink += omp_get_thread_num();
  }
  std::printf("omp parallel if (false)      %8.1f ns\n", ns_per(t0, reps));
  for (int team : {1, 2}) {
    t0 = Clock::now();
    for (long i = 0; i < reps; ++i) {
#pragma omp parallel num_threads(team)
      {
#pragma omp atomic
        sink += omp_get_thread_num();
      }
    }
    std::printf("omp parallel num_threads(%d) %8.1f ns\n", team, ns_per(t0, reps));
  }
  t0 = Clock::now();
#pragma omp parallel num_threads(2)
  for (long i = 0; i < reps; ++i) {
#pragma omp barrier
  }
  std::printf("omp barrier, 2 threads       %8.1f ns\n", ns_per(t0, reps));
  return sink == 42 ? 1 : 0;
}
