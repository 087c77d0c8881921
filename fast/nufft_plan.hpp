// Stage 0 of the NUFFT: the plan. Which kernel (width, beta, upsampling) a pass uses for the
// requested absolute tolerance (kernel_for_pass), what it costs (plan_cost) and how much memory it
// needs (estimate_bytes and check_memory, declared in fast/structure_factor.hpp); the fitted
// polynomial of each kernel, computed once per process.
#pragma once
#include "fast/es_kernel.hpp"
#include "fast/structure_factor.hpp"

namespace jampack::fast {

// The kernel of one pass for tolerance o.tol and image bound s_bound: at o.upsampling if set,
// else at sigma 2 or 3, whichever plan_cost prefers (and fits the memory limit). eps_k receives
// the kernel's target aliasing level.
EsKernel kernel_for_pass(const QVectorSet& set, std::size_t n_points, const SqOptions& o,
                         double s_bound, double* eps_k);
// Modelled time of a pass (spreading + FFT), in arbitrary units: only ratios matter.
double plan_cost(const QVectorSet& set, std::size_t n_points, const EsKernel& kernel);

}  // namespace jampack::fast

namespace jampack::fast::nufft {

// The fitted polynomial of a kernel and its aliasing error at the kernel's upsampling, computed
// once per process (a fit takes 2-8 ms: a plan at sigma 3 compares two kernels, and the pass then
// spreads one of them).
struct FittedKernel {
  EsPolynomial poly;
  double aliasing_error;
};
const FittedKernel& fitted(const EsKernel& k);

// The memory a pass may use: SqOptions::memory_limit_gb, or 90% of MemAvailable.
double memory_limit_bytes(const SqOptions& o);

}  // namespace jampack::fast::nufft
