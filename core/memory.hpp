// Large arrays: ask the kernel for transparent huge pages before first touch.
//
// A 1e7-particle run touches ~1 GB of fresh memory (positions, fractional coordinates, sorted
// copies, the fine grid). With 4 KB pages that is ~250 000 page faults, which on a virtual machine
// can cost more than the whole NUFFT (BENCHMARKS.md). madvise(MADV_HUGEPAGE)
// on the untouched allocation lets the kernel back it with 2 MB pages where THP is in "madvise"
// mode (Debian's default). A hint only: without THP nothing changes but speed.
#pragma once
#include <cstddef>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace jampack {

// 90% of the memory the kernel reports available now (/proc/meminfo MemAvailable), in bytes; 8e9
// where it cannot be read. What a request may use without pushing the machine into swap.
double available_memory_bytes();

// This process's peak resident memory so far (getrusage ru_maxrss), in GB (1e9 bytes).
double peak_memory_gb();

// The OpenMP threads a command runs with: `requested` if > 0, else all (omp_get_max_threads()).
int threads_or_all(int requested);

// Throws ResourceError "WHAT would need X GB, more than the Y GB available[; SUGGESTION]" if
// `bytes` exceed available_memory_bytes() (or are not finite). Called before an allocation whose
// size comes from an input (a header's atom count, a dataset's shape, a q range), so that a
// claimed size is refused with its source named instead of ending in std::bad_alloc.
void check_memory(double bytes, const std::string& what, const std::string& suggestion = "");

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

// An array of n trivially constructible T left uninitialised, huge pages advised: no serial
// memset, so its pages are first touched by the code that fills it (an OpenMP loop faults them in
// on every thread). For arrays every element of which is written before it is read. (The S(q)
// sort's 28 MB at N = 1e6 spent ~12 ms in resize_large's one-thread zeroing and faults.)
template <class T>
class UninitializedArray {
  static_assert(std::is_trivially_default_constructible_v<T>);

 public:
  UninitializedArray() = default;
  explicit UninitializedArray(std::size_t n) : data_(new T[n]), size_(n) {
    advise_huge_pages(data_.get(), n * sizeof(T));
  }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t size_ = 0;
};

}  // namespace jampack
