#include "fast/nufft_fft.hpp"

#include <map>
#include <mutex>
#include <tuple>

#include "core/errors.hpp"

namespace jampack::fast::nufft {
namespace {

std::mutex fftw_planner_mutex;  // FFTW's planner is not thread-safe; fftw_execute* is

// The plans of this process, by (dims, n1, n2, n3, threads): made once (a few kB each, a handful
// per run), destroyed at exit so that every byte FFTW allocated for them is freed.
class PlanCache {
 public:
  ~PlanCache() {
    for (auto& [key, plan] : plans_) fftw_destroy_plan(plan);
  }
  fftw_plan get(double* G, const GridShape& g, int threads) {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex);
    const auto key = std::make_tuple(g.dims, g.n1, g.n2, g.n3, threads);
    if (const auto it = plans_.find(key); it != plans_.end()) return it->second;
    fftw_plan_with_nthreads(threads);
    auto* out = reinterpret_cast<fftw_complex*>(G);
    const fftw_plan plan =
        g.dims == 3 ? fftw_plan_dft_r2c_3d(static_cast<int>(g.n3), static_cast<int>(g.n2),
                                           static_cast<int>(g.n1), G, out, FFTW_ESTIMATE)
                    : fftw_plan_dft_r2c_2d(static_cast<int>(g.n2), static_cast<int>(g.n1), G, out,
                                           FFTW_ESTIMATE);
    if (!plan) throw NumericalError("FFTW could not create a plan for the fine grid");
    plans_.emplace(key, plan);
    return plan;
  }

 private:
  std::map<std::tuple<int, long, long, long, int>, fftw_plan> plans_;
};

fftw_plan plan_for(double* G, const GridShape& g, int threads) {
  static PlanCache cache;
  return cache.get(G, g, threads);
}

}  // namespace

void fft_in_place(double* G, const GridShape& g, int threads) {
  fftw_execute_dft_r2c(plan_for(G, g, threads), G, reinterpret_cast<fftw_complex*>(G));
}

}  // namespace jampack::fast::nufft
