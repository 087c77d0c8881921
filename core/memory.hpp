// Large arrays: ask the kernel for transparent huge pages before first touch.
//
// A 1e7-particle run touches ~1 GB of fresh memory (positions, fractional coordinates, sorted
// copies, the fine grid). With 4 KB pages that is ~250 000 page faults, which on a virtual machine
// cost more than the whole NUFFT (measured: ~40% of `jampack sq` at N = 1e7). madvise(MADV_HUGEPAGE)
// on the untouched allocation lets the kernel back it with 2 MB pages where THP is in "madvise"
// mode (Debian's default). A hint only: without THP nothing changes but speed.
#pragma once
#include <cstddef>
#include <vector>

namespace jampack {

// Advises huge pages for the page-aligned interior of [p, p + bytes); no-op below 4 MB.
void advise_huge_pages(void* p, std::size_t bytes);

// v.resize(n) (value-initialised), with huge pages advised when the storage is new and large.
template <class T>
void resize_large(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) {
    std::vector<T> fresh;
    fresh.reserve(n);
    advise_huge_pages(fresh.data(), n * sizeof(T));
    fresh.insert(fresh.end(), v.begin(), v.end());
    v.swap(fresh);
  }
  v.resize(n);
}

}  // namespace jampack
