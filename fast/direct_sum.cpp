#include "fast/direct_sum.hpp"

#include <algorithm>
#include <array>

#include "fast/sincos_turns.hpp"

namespace jampack::fast {
namespace {

constexpr std::size_t chunk_points = 2048;  // 48 kB of coordinates: stays in L2 for 8 vectors
constexpr std::size_t block_vectors = 8;

}  // namespace

std::vector<double> direct_structure_factor(const FractionalPoints& points, const QVectorSet& set,
                                            const std::vector<std::size_t>& indices) {
  const std::size_t n = points.size();
  const int d = points.dims;
  std::vector<double> S(indices.size(), 0.0);
  if (n == 0) return S;
  const std::size_t chunks = (n + chunk_points - 1) / chunk_points;
  // Real and imaginary part of F per chunk and vector of the current block.
  std::vector<double> partial(2 * block_vectors * chunks);
  for (std::size_t first = 0; first < indices.size(); first += block_vectors) {
    const std::size_t nv = std::min(block_vectors, indices.size() - first);
    std::array<double, 3 * block_vectors> hkl{};
    for (std::size_t v = 0; v < nv; ++v)
      for (int a = 0; a < 3; ++a) hkl[3 * v + a] = set.hkl[indices[first + v]][a];
#pragma omp parallel for schedule(static)
    for (long c = 0; c < static_cast<long>(chunks); ++c) {
      const std::size_t j0 = static_cast<std::size_t>(c) * chunk_points;
      const std::size_t m = std::min(chunk_points, n - j0);
      alignas(64) double s1[chunk_points], s2[chunk_points], s3[chunk_points];
      for (std::size_t j = 0; j < m; ++j) {
        s1[j] = points.s[d * (j0 + j)];
        s2[j] = points.s[d * (j0 + j) + 1];
        s3[j] = d == 3 ? points.s[d * (j0 + j) + 2] : 0.0;
      }
      for (std::size_t v = 0; v < nv; ++v) {
        const double h = hkl[3 * v], k = hkl[3 * v + 1], l = hkl[3 * v + 2];
        double re = 0, im = 0;
#pragma omp simd reduction(+ : re, im)
        for (std::size_t j = 0; j < m; ++j) {
          double sn, cs;
          sincos_turns(h * s1[j] + k * s2[j] + l * s3[j], sn, cs);
          re += cs;
          im -= sn;
        }
        partial[2 * (block_vectors * c + v)] = re;
        partial[2 * (block_vectors * c + v) + 1] = im;
      }
    }
    for (std::size_t v = 0; v < nv; ++v) {
      double re = 0, im = 0;
      for (std::size_t c = 0; c < chunks; ++c) {
        re += partial[2 * (block_vectors * c + v)];
        im += partial[2 * (block_vectors * c + v) + 1];
      }
      S[first + v] = (re * re + im * im) / static_cast<double>(n);
    }
  }
  return S;
}

}  // namespace jampack::fast
