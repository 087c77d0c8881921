#include "core/memory.hpp"

#include <sys/mman.h>

#include <cstdint>

namespace jampack {

void advise_huge_pages(void* p, std::size_t bytes) {
  constexpr std::size_t page = 4096, threshold = std::size_t{4} << 20;
  if (p == nullptr || bytes < threshold) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / page * page;
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

}  // namespace jampack
