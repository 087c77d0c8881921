#include "core/binning.hpp"

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numbers>

#include "core/errors.hpp"

namespace jampack {

std::vector<SqBin> bin_by_q(const QVectorSet& set, const std::vector<double>& S, double dq) {
  if (!(dq > 0) || !std::isfinite(dq))
    throw InputError(fmt::format("bin width dq = {} must be a positive number", dq));
  if (S.size() != set.size())
    throw InputError(fmt::format("bin_by_q: {} S values for {} vectors", S.size(), set.size()));
  struct Acc {
    double sq = 0, sS = 0, sS2 = 0;
    long n = 0;
  };
  // Bin of |q|: centred on multiples of dq.
  auto bin_of = [dq](double q) { return static_cast<long>(std::floor(q / dq + 0.5)); };
  std::map<long, Acc> acc;
  for (std::size_t i = 0; i < set.size(); ++i) {
    auto& a = acc[bin_of(set.q_norm[i])];
    a.sq += set.q_norm[i];
    a.sS += S[i];
    a.n += 1;
  }
  // Second pass for a numerically stable variance about the bin mean.
  for (std::size_t i = 0; i < set.size(); ++i) {
    auto& a = acc[bin_of(set.q_norm[i])];
    const double d = S[i] - a.sS / a.n;
    a.sS2 += d * d;
  }
  std::vector<SqBin> bins;
  for (const auto& [b, a] : acc) {
    SqBin out;
    out.q_mean = a.sq / a.n;
    out.S_mean = a.sS / a.n;
    out.S_sem = a.n > 1 ? std::sqrt(a.sS2 / (a.n - 1) / a.n) : 0.0;
    out.n_vectors = 2 * a.n;
    bins.push_back(out);
  }
  return bins;
}

double default_bin_width(const Box& box, int dims) {
  const Eigen::Matrix3d& H = box.matrix();
  double lmax = 0;
  for (int i = 0; i < dims; ++i)
    lmax = std::max(lmax, dims == 3 ? H.col(i).norm() : H.col(i).head<2>().norm());
  return 2 * std::numbers::pi / lmax;
}

// Default q_max: 1.6 times 2 pi rho^{1/3}, past the primary peak and its first minimum in a dense
// packing (q sigma ~ 7 and ~10 at phi = 0.6 for unit diameter), lowered on large boxes so that no
// Miller index exceeds 127 (a fine grid of at most ~512^3, 1 GB); --qmax and --fold go further.
double default_q_max(const Box& box, std::size_t n, int dims) {
  const double rho = n / (dims == 3 ? box.volume() : box.lx() * box.ly());
  const double q_peak = 1.6 * 2 * std::numbers::pi * std::pow(rho, 1.0 / dims);
  return std::min(q_peak, 127 * default_bin_width(box, dims));
}

}  // namespace jampack
