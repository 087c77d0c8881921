// What this CPU can do for the spreader's row loop, stripped of everything else: the throughput of
// 512-bit FMAs alone, of 512-bit loads alone, and of the row loop's own instruction mix (per plane
// and point: 9 broadcast loads, each feeding 2 FMAs into 18 independent accumulators; W = 9, two
// window vectors per row), timed in loops of fixed inline assembly so that no compiler choice is
// measured. The row loop of fast/structure_factor.cpp cannot run faster than the "9 bcast + 18
// fma" line; at W = 9 a point is 9 such iterations (one per plane), at W = 8 8 iterations of 8
// broadcasts and 16 FMAs. Not a test and not part of the CMake build (x86-64 with AVX-512 only):
//
//   g++ -O2 -march=native -o /tmp/fma_probe compare/bench/fma_probe.cpp && /tmp/fma_probe
//
// Prints ns per iteration (median of 5 timings of 1e8 iterations) and the row-loop ceiling in
// points per second it implies. BENCHMARKS.md (2026-12-17, 03bf194) has the figures of the Xeon VM.
#if !defined(__AVX512F__) || !defined(__x86_64__)
#include <cstdio>
int main() {
  std::puts("fma_probe: needs x86-64 with AVX-512 (compile with -march=native on such a CPU)");
  return 0;
}
#else
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

alignas(64) static double memory[1024];

#define LOOP(body)                                                                          \
  asm volatile("vxorpd %%zmm0, %%zmm0, %%zmm0\n vxorpd %%zmm1, %%zmm1, %%zmm1\n 1:\n" body \
               "dec %[n]\n jnz 1b\n"                                                        \
               : [n] "+r"(left)                                                             \
               : [m] "r"(memory)                                                            \
               : "memory", "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7",  \
                 "xmm8", "xmm9", "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "xmm15",      \
                 "xmm16", "xmm17", "xmm18", "xmm19", "xmm20", "xmm21", "xmm22", "xmm23",    \
                 "xmm24", "xmm25", "xmm26", "xmm27", "xmm28")
#define BCAST(i, r) "vbroadcastsd " #i "(%[m]), %%zmm" #r "\n"
#define LOADV(i, r) "vmovapd " #i "*8(%[m]), %%zmm" #r "\n"
#define FMA(acc, r) "vfmadd231pd %%zmm0, %%zmm" #r ", %%zmm" #acc "\n"
#define NINE(M) M(0, 2) M(8, 3) M(16, 4) M(24, 5) M(32, 6) M(40, 7) M(48, 8) M(56, 9) M(64, 10)
// 18 FMAs into 18 independent accumulators (11..28), two per broadcast register 2..10: each
// accumulator takes one FMA per iteration, so the 4-cycle FMA latency never binds.
#define EIGHTEEN_FMA                                                                            \
  FMA(11, 2) FMA(12, 2) FMA(13, 3) FMA(14, 3) FMA(15, 4) FMA(16, 4) FMA(17, 5) FMA(18, 5)       \
  FMA(19, 6) FMA(20, 6) FMA(21, 7) FMA(22, 7) FMA(23, 8) FMA(24, 8) FMA(25, 9) FMA(26, 9)       \
  FMA(27, 10) FMA(28, 10)

static double ns_per_iteration(int variant) {
  constexpr long iterations = 100000000;
  std::vector<double> t;
  for (int r = 0; r < 5; ++r) {
    long left = iterations;
    const auto t0 = std::chrono::steady_clock::now();
    switch (variant) {
      case 0: LOOP(EIGHTEEN_FMA); break;
      case 1: LOOP(NINE(BCAST)); break;
      case 2: LOOP(NINE(LOADV)); break;
      case 3: LOOP(NINE(BCAST) EIGHTEEN_FMA); break;
      case 4: LOOP(NINE(LOADV) EIGHTEEN_FMA); break;
    }
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[2] / iterations * 1e9;
}

int main() {
  const char* names[] = {"18 fma", "9 bcast", "9 zmm loads", "9 bcast + 18 fma",
                         "9 zmm loads + 18 fma"};
  double ns[5];
  for (int v = 0; v < 5; ++v) {
    ns[v] = ns_per_iteration(v);
    std::printf("%-22s %.2f ns/iteration\n", names[v], ns[v]);
  }
  std::printf("18 fma alone: %.3g zmm FMA/s\n", 18 / ns[0] * 1e9);
  std::printf("row-loop ceiling (\"9 bcast + 18 fma\" per plane): W = 9 %.3g points/s, W = 8 %.3g points/s\n",
              1e9 / (9 * ns[3]), 1e9 / (8 * ns[3] * 16.0 / 18.0));
  return 0;
}
#endif
