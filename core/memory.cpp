#include "core/memory.hpp"

#include <omp.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <fstream>

#include "core/errors.hpp"

namespace jampack {

double available_memory_bytes() {
  std::ifstream f("/proc/meminfo");
  std::string key, unit;
  long kb;
  while (f >> key >> kb >> unit)
    if (key == "MemAvailable:") return 0.9 * static_cast<double>(kb) * 1024.0;
  return 8e9;
}

void check_memory(double bytes, const std::string& what, const std::string& suggestion) {
  const double available = available_memory_bytes();
  if (std::isfinite(bytes) && bytes <= available) return;
  throw ResourceError(fmt::format("{} would need {} GB, more than the {:.3g} GB available{}{}",
                                  what, std::isfinite(bytes) ? fmt::format("{:.3g}", bytes * 1e-9) : "unboundedly many",
                                  available * 1e-9, suggestion.empty() ? "" : "; ", suggestion));
}

void advise_huge_pages(void* p, std::size_t bytes) {
  constexpr std::size_t page = 4096, threshold = std::size_t{4} << 20;
  if (p == nullptr || bytes < threshold) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / page * page;
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

double peak_memory_gb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) * 1024e-9;
}

int threads_or_all(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

}  // namespace jampack
