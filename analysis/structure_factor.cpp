#include "analysis/structure_factor.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>

#include "compare/sq_checked.hpp"
#include "core/errors.hpp"
#include "reference/structure_factor.hpp"

namespace jampack::analysis {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string slab_text(const StructureFactorParams& p) {
  if (!p.slab) return std::string();
  return p.slab_label.empty() ? fmt::format("{}:{}", p.slab->first, p.slab->second) : p.slab_label;
}

}  // namespace

StructureFactor::StructureFactor(StructureFactorParams p) : params_(std::move(p)) {
  const auto positive_or_default = [](double v, const char* what) {
    if (!std::isfinite(v) || v < 0)
      throw InputError(fmt::format("structure factor: {} = {}: expected a finite number > 0 (or 0 for the default)", what, v));
  };
  positive_or_default(params_.q_max, "q_max");
  positive_or_default(params_.dq, "dq");
  if (!std::isfinite(params_.tol) || !(params_.tol > 0))
    throw InputError(fmt::format("structure factor: tol = {}: expected a finite number > 0", params_.tol));
  if (params_.fold < 1 || params_.fold > (1 << 20))
    throw InputError(fmt::format("structure factor: fold = {}: expected an integer in [1, {}]", params_.fold, 1 << 20));
  if (params_.dims != 2 && params_.dims != 3)
    throw InputError(fmt::format("structure factor: dims = {}: expected 3, or 2 (q_z = 0)", params_.dims));
  if (params_.slab && params_.dims != 2)
    throw InputError("structure factor: a slab selects the particles of a bed for the 2D (q_z = 0) S(q); set dims = 2");
  if (params_.slab && !(std::isfinite(params_.slab->first) && std::isfinite(params_.slab->second) &&
                        params_.slab->first < params_.slab->second))
    throw InputError(fmt::format("structure factor: slab {}: expected z0 < z1, both finite", slab_text(params_)));
  if (params_.threads < 0)
    throw InputError(fmt::format("structure factor: threads = {}: expected >= 1, or 0 for all", params_.threads));
  if (!(params_.upsampling == 0 || (params_.upsampling > 1 && std::isfinite(params_.upsampling))))
    throw InputError(fmt::format("structure factor: upsampling = {}: expected 0 (automatic) or a number > 1", params_.upsampling));
  if (!std::isfinite(params_.memory_limit_gb) || params_.memory_limit_gb < 0)
    throw InputError(fmt::format("structure factor: memory limit {} GB: expected a number > 0 (or 0 for 90 % of the "
                                 "available memory)", params_.memory_limit_gb));
}

PerVectorRows per_vector_rows(const QVectorSet& set, const std::vector<double>& S) {
  PerVectorRows r;
  for (std::size_t i = 0; i < set.size(); ++i)
    for (int sign : {1, -1}) {
      const auto& m = set.hkl[i];
      const auto& q = set.q[i];
      r.h.push_back(sign * m[0]);
      r.k.push_back(sign * m[1]);
      r.l.push_back(sign * m[2]);
      r.qx.push_back(sign * q(0) + 0.0);
      r.qy.push_back(sign * q(1) + 0.0);
      r.qz.push_back(sign * q(2) + 0.0);
      r.q.push_back(set.q_norm[i]);
      r.S.push_back(S[i]);
    }
  return r;
}

FractionalPoints structure_factor_points(const Box& box, const Particles& particles, const StructureFactorParams& p) {
  return p.slab ? fractional_points(box, particles, p.dims, p.slab->first, p.slab->second)
                : fractional_points(box, particles, p.dims);
}

StructureFactorPlan StructureFactor::plan() const { return StructureFactorPlan(*this); }

StructureFactorResult StructureFactor::compute(const Box& box, const Particles& particles, const std::string& source,
                                               const std::function<void(const std::string&)>& progress) const {
  return plan().set_points(box, particles, source).execute(progress);
}

StructureFactorResult StructureFactor::compute(const Box& box, const FractionalPoints& pts, const std::string& source,
                                               const std::function<void(const std::string&)>& progress) const {
  return plan().set_points(box, pts, source).execute(progress);
}

StructureFactorPlan& StructureFactorPlan::set_points(const Box& box, const Particles& particles,
                                                     const std::string& source) {
  own_points_ = structure_factor_points(box, particles, params_);
  return set_points(box, own_points_, source);
}

StructureFactorPlan& StructureFactorPlan::set_points(const Box& box, const FractionalPoints& pts,
                                                     const std::string& source) {
  const StructureFactorParams& a = params_;
  if (pts.dims != a.dims)
    throw InputError(fmt::format("structure factor of {}: points with {} coordinates for a {}D S(q)", source, pts.dims, a.dims));
  if (pts.size() == 0)
    throw InputError(fmt::format("{}: no particles {}", source, a.slab ? "in the slab " + slab_text(a) : "in the file"));
  source_ = source;
  if (!set_valid_ || box.matrix() != box_.matrix() || (a.q_max == 0 && pts.size() != n_for_set_))
    set_box(box, pts.size());
  box_ = box;
  points_ = &pts;
  return *this;
}

void StructureFactorPlan::set_box(const Box& box, std::size_t n_points) {
  const StructureFactorParams& a = params_;
  q_max_ = a.q_max > 0 ? a.q_max : default_q_max(box, n_points, a.dims);
  low_ = half_space_vectors(box, q_max_ / a.fold, a.dims, 1);
  high_ = a.fold > 1 ? half_space_vectors(box, q_max_, a.dims, a.fold) : QVectorSet{};
  set_ = a.fold > 1 ? concatenate(low_, high_) : low_;
  set_valid_ = set_.size() > 0;  // else the next set_points builds again
  if (!set_valid_) {
    throw ParameterError(fmt::format(
        "no wavevector of {}'s reciprocal lattice has 0 < |q| <= {:.6g}{}; the shortest reciprocal basis vector has |q| = "
        "{:.6g} (raise q_max{})",
        source_, q_max_ / a.fold, a.fold > 1 ? fmt::format(" (q_max / fold), nor a multiple of {} below q_max", a.fold) : "",
        reciprocal_basis(box, a.dims).colwise().norm().head(a.dims).minCoeff(), a.fold > 1 ? " or lower fold" : ""));
  }
  dq_ = a.dq > 0 ? a.dq : default_bin_width(box, a.dims);
  n_for_set_ = n_points;
  ++vector_builds_;
}

StructureFactorResult StructureFactorPlan::execute(const std::function<void(const std::string&)>& progress) const {
  if (!points_) throw std::logic_error("StructureFactorPlan::execute before set_points");
  const StructureFactorParams& a = params_;
  const FractionalPoints& pts = *points_;
  const QVectorSet &low = low_, &high = high_, &set = set_;
  const auto say = [&](const std::string& m) { if (progress) progress(m); };
  const int dims = a.dims;
  StructureFactorResult r;
  r.n_points = pts.size();
  r.q_max = q_max_;
  r.vectors = set_;
  r.dq = dq_;

  r.provenance.push_back(fmt::format("structure factor: {}D, N = {}{}, q_max = {:.17g}, dq = {:.17g}, "
                                     "fold = {}, vectors (half space) = {}",
                                     dims, pts.size(), a.slab ? " in slab " + slab_text(a) : "", r.q_max, r.dq, a.fold,
                                     set.size()));
  r.provenance.push_back("S(q) = |sum_j exp(-i q.r_j)|^2 / N; q = 0 excluded; S(-q) = S(q)");

  const auto t_start = Clock::now();
  if (a.method == Method::reference) {
    say(fmt::format("direct sum over {} vectors x {} particles", set.size(), pts.size()));
    r.S = reference::structure_factor(pts, set);
    r.provenance.push_back("method: reference (direct sum, double precision)");
    r.seconds_compute = since(t_start);
  } else {
    say(fmt::format("NUFFT over {} vectors x {} particles, tol {:.1e}", set.size(), pts.size(), a.tol));
    r.provenance.push_back(fmt::format("method: fast, absolute tolerance per S value {:.3g}", a.tol));
    // The fast method with its own bound, then the gate on `check` vectors (the strongest peaks
    // first), repeating with a larger image bound if the gate finds an error above tol.
    fast::SqOptions o;
    o.tol = a.tol;
    o.upsampling = a.upsampling;
    o.threads = a.threads;
    o.memory_limit_gb = a.memory_limit_gb;
    std::string folded_summary;
    auto evaluate = [&](const fast::SqOptions& opt, fast::SqReport& rep_out) {
      std::vector<double> values = fast::structure_factor(pts, low, opt, &rep_out);
      folded_summary.clear();
      if (a.fold > 1) {  // the fold merge: the sub-lattice's vectors above low's q_max appended
        fast::SqReport rep_high;
        const std::vector<double> S_high = fast::structure_factor(pts, high, opt, &rep_high);
        for (const std::size_t i : above(high, low.q_max)) values.push_back(S_high[i]);
        folded_summary = "folded part: " + rep_high.summary();
        rep_out.seconds_sort += rep_high.seconds_sort;
        rep_out.seconds_spread += rep_high.seconds_spread;
        rep_out.seconds_fft += rep_high.seconds_fft;
        rep_out.seconds_deconvolve += rep_high.seconds_deconvolve;
        rep_out.predicted_error = std::max(rep_out.predicted_error, rep_high.predicted_error);
      }
      return values;
    };
    auto check = [&](const std::vector<double>& values) {
      if (a.check == 0) return compare::SqComparison{};  // no gate asked for: passes
      const compare::SqComparison c = compare::spot_check_sq(pts, set, values, a.tol, a.check);
      if (!c.passed())
        say(fmt::format("spot check max |dS| = {:.3g} > tol; repeating with a larger image bound", c.max_abs_error));
      return c;
    };
    const compare::CheckedSq checked = compare::checked_structure_factor(o, evaluate, check);
    r.S = checked.S;
    r.report = checked.report;
    r.check = checked.check;
    r.attempts = checked.attempts;
    r.seconds_check = checked.seconds_check;
    r.seconds_compute = since(t_start) - r.seconds_check;
    r.provenance.push_back(r.report.summary());
    if (!folded_summary.empty()) r.provenance.push_back(folded_summary);
    if (a.check > 0)
      r.provenance.push_back(fmt::format(
          "spot check against the direct sum on {} vectors: max |dS| = {:.3g} (tol {:.3g}){}", r.check.n_compared,
          r.check.max_abs_error, a.tol,
          r.attempts > 1 ? fmt::format(", after {} repeat(s) with a larger image bound", r.attempts - 1) : ""));
  }
  for (const double v : r.S)
    if (!std::isfinite(v)) throw NumericalError("S(q) has a non-finite value; nothing written (please report the input)");
  r.bins = bin_by_q(set, r.S, r.dq);
  return r;
}

}  // namespace jampack::analysis
