// The static structure factor as a compute object (freud's shape, FINUFFT's plan):
//   S(q) = |sum_j exp(-i q.r_j)|^2 / N
// on the reciprocal lattice of the periodic (triclinic) box, every half-space q = h b1 + k b2 + l b3
// with 0 < |q| <= q_max (3D), or the in-plane lattice with q_z = 0 (2D, optionally the particles of
// a slab z0 <= z < z1 only), binned by |q| (core/binning.hpp). Method::fast is the type-1 NUFFT
// (fast/structure_factor.hpp) with an absolute bound `tol` on every S value, checked against the
// direct sum on `check` vectors and repeated with a larger image bound if the check fails
// (compare/sq_checked.hpp); Method::reference is the direct sum. fold M > 1: every vector up to
// q_max / M, and above it only the sub-lattice M (h,k,l) b, both on grids of the same size.
// Parameters are validated by the constructor (InputError naming the quantity); compute() throws
// ParameterError when the box has no wavevector below q_max, NumericalError for a non-finite S.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/method.hpp"
#include "compare/sq_compare.hpp"
#include "core/binning.hpp"
#include "core/box.hpp"
#include "core/particles.hpp"
#include "core/qvectors.hpp"
#include "fast/structure_factor.hpp"

namespace jampack::analysis {

struct StructureFactorParams {
  double q_max = 0;             // largest |q| (inverse length); 0: default_q_max (core/binning.hpp)
  double dq = 0;                // bin width in |q|; 0: default_bin_width
  double tol = 1e-6;            // fast: absolute error bound on each S value
  Method method = Method::fast;
  int fold = 1;                 // >= 1
  int dims = 3;                 // 3, or 2 (q_z = 0)
  std::optional<std::pair<double, double>> slab;  // 2D only: particles with z0 <= z < z1
  std::string slab_label;       // how provenance and messages write the slab (empty: "z0:z1" in full)
  int threads = 0;              // OpenMP threads; 0: all
  double upsampling = 0;        // fast: fine grid / modes; 0 automatic, else > 1
  double memory_limit_gb = 0;   // fast: refuse above this (0: 90 % of MemAvailable)
  std::size_t check = 8;        // fast: vectors the direct sum re-evaluates (0: no gate)
};

struct StructureFactorResult {
  QVectorSet vectors;           // the half-space vectors, sorted by |q| (the folded part after)
  std::vector<double> S;        // S of each vector (S(-q) = S(q))
  std::vector<SqBin> bins;      // binned by |q| at dq
  std::size_t n_points = 0;     // particles used (those of the slab in 2D)
  double q_max = 0, dq = 0;     // as used (defaults resolved)
  fast::SqReport report;        // fast: the last attempt's plan, timings, predicted error
  compare::SqComparison check;  // fast: the gate's last comparison (n_compared 0: no gate)
  int attempts = 0;             // fast: plans run (> 1: the image bound was raised)
  double seconds_compute = 0, seconds_check = 0;
  // What was computed and how, one line each, in the order `jampack sq` writes them as # lines.
  std::vector<std::string> provenance;
};

// Every vector of a set and its negative, in the set's order (q, then -q): Miller indices, the
// Cartesian q (a component -0 written as 0), |q| and S. The rows of `jampack sq --per-vector`
// and of the Python module's per_vector().
struct PerVectorRows {
  std::vector<std::int64_t> h, k, l;
  std::vector<double> qx, qy, qz, q, S;
  std::size_t size() const { return h.size(); }
};
PerVectorRows per_vector_rows(const QVectorSet& set, const std::vector<double>& S);

// The particles S(q) is computed from: fractional coordinates of all of them (3D), or of the slab's
// (2D). A caller may free the particles afterwards (N = 1e7: 0.3 GB less at the peak).
FractionalPoints structure_factor_points(const Box& box, const Particles& particles, const StructureFactorParams& params);

class StructureFactorPlan;

class StructureFactor {
 public:
  explicit StructureFactor(StructureFactorParams params);
  const StructureFactorParams& params() const { return params_; }
  // plan -> set points -> execute, for several point sets (StructureFactorPlan below).
  StructureFactorPlan plan() const;
  // One point set: plan().set_points(...).execute(...). `source` names the input in messages (a
  // file name, or "the points"); `progress`, if set, receives a line at each stage (reading is the
  // caller's).
  StructureFactorResult compute(const Box& box, const Particles& particles, const std::string& source,
                                const std::function<void(const std::string&)>& progress = {}) const;
  // The same on fractional coordinates already made (structure_factor_points(box, particles, params)).
  StructureFactorResult compute(const Box& box, const FractionalPoints& points, const std::string& source,
                                const std::function<void(const std::string&)>& progress = {}) const;

 private:
  StructureFactorParams params_;
};

// FINUFFT's shape: the plan holds the checked parameters; set_points takes a box and its points,
// resolves q_max and dq (their defaults depend on the box and N) and builds the vector set (with
// fold M, its two parts) -- kept, not rebuilt, while later point sets come in the same box with the
// same N (a time sequence at fixed volume); execute runs the method, the fold merge and the gate on
// the points last set. Points given as FractionalPoints are referred to, not copied (FINUFFT's
// setpts): the caller keeps them alive until execute; from Particles the plan makes its own.
class StructureFactorPlan {
 public:
  explicit StructureFactorPlan(const StructureFactor& sf) : params_(sf.params()) {}
  StructureFactorPlan(const StructureFactorPlan&) = delete;  // it may refer to its own points
  StructureFactorPlan& operator=(const StructureFactorPlan&) = delete;
  StructureFactorPlan& set_points(const Box& box, const FractionalPoints& points, const std::string& source);
  StructureFactorPlan& set_points(const Box& box, const Particles& particles, const std::string& source);
  StructureFactorResult execute(const std::function<void(const std::string&)>& progress = {}) const;
  const QVectorSet& vectors() const { return set_; }
  std::size_t vector_builds() const { return vector_builds_; }  // times the vector set was built

 private:
  void set_box(const Box& box, std::size_t n_points);
  StructureFactorParams params_;
  Box box_;
  std::size_t n_for_set_ = 0;         // N the set was built for (the default q_max depends on it)
  QVectorSet low_, high_, set_;       // |q| <= q_max / fold; the sub-lattice fold above it; both
  double q_max_ = 0, dq_ = 0;
  std::size_t vector_builds_ = 0;
  bool set_valid_ = false;
  FractionalPoints own_points_;       // set_points(Particles)
  const FractionalPoints* points_ = nullptr;
  std::string source_;
};

}  // namespace jampack::analysis
