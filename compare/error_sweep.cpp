#include "compare/error_sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <random>

#include "compare/test_configurations.hpp"
#include "core/errors.hpp"
#include "fast/structure_factor.hpp"
#include "reference/structure_factor.hpp"

namespace jampack::compare {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

std::vector<SweepRow> run_error_sweep(const SweepOptions& o, std::vector<std::string>* notes) {
  std::vector<SweepRow> rows;
  for (const std::size_t n : o.sizes) {
    const double L = std::cbrt(n / 1.2);
    const Box box = Box::from_lammps(0, L, 0, L, 0, L);
    const Snapshot snap = random_configuration(n, box, 7 + n);
    const FractionalPoints pts = fractional_points(box, snap.particles);
    const QVectorSet set = half_space_vectors(box, o.q_max);
    std::vector<std::size_t> idx(set.size());
    std::iota(idx.begin(), idx.end(), 0);
    if (static_cast<double>(n) * set.size() > o.full_limit && o.subset < set.size()) {
      std::mt19937_64 rng(20261214);
      std::shuffle(idx.begin(), idx.end(), rng);
      idx.resize(o.subset);
      std::sort(idx.begin(), idx.end());
    }
    auto t0 = Clock::now();
    const std::vector<double> S_ref = reference::structure_factor(pts, set, idx);
    const double t_ref = since(t0);
    for (const double up : o.upsamplings)
      for (const double tol : o.tols) {
        fast::SqOptions fo;
        fo.tol = tol;
        fo.upsampling = up;
        SweepRow r;
        r.n = n;
        r.vectors = set.size();
        r.compared = idx.size();
        r.tol = tol;
        r.upsampling = up;
        r.t_ref_compared = t_ref;
        r.t_ref_all = t_ref * set.size() / idx.size();
        std::vector<double> times;
        std::vector<double> S;
        try {
          for (int k = 0; k < std::max(1, o.repeats); ++k) {
            fast::SqReport rep;
            t0 = Clock::now();
            S = fast::structure_factor(pts, set, fo, &rep);
            times.push_back(since(t0));
            r.width = rep.kernel.width;
            r.sigma = rep.kernel.upsampling;
          }
        } catch (const NumericalError& e) {
          if (notes) notes->push_back(fmt::format("N={} upsampling={} tol={:.0e}: {}", n, up, tol, e.what()));
          continue;
        }
        std::sort(times.begin(), times.end());
        r.t_fast = times[times.size() / 2];
        double s2 = 0;
        for (std::size_t i = 0; i < idx.size(); ++i) {
          const double e = std::abs(S[idx[i]] - S_ref[i]);
          r.max_error = std::max(r.max_error, e);
          s2 += e * e;
        }
        r.rms_error = std::sqrt(s2 / idx.size());
        rows.push_back(r);
      }
  }
  return rows;
}

std::string sweep_csv_header() {
  return "n,vectors,compared,upsampling,sigma,tol,width,max_error,rms_error,t_fast,t_ref_compared,t_ref_all\n";
}

std::string sweep_csv_row(const SweepRow& r) {
  return fmt::format("{},{},{},{},{},{:.1e},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", r.n, r.vectors,
                     r.compared, r.upsampling, r.sigma, r.tol, r.width, r.max_error, r.rms_error, r.t_fast,
                     r.t_ref_compared, r.t_ref_all);
}

}  // namespace jampack::compare
