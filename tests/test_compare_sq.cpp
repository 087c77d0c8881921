// The gate: on every standard case and tolerance, max |S_fast - S_reference| <= tol for every
// vector (the fast method's contract, fast/structure_factor.hpp).
#define BOOST_TEST_MODULE compare_sq
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>

#include "analysis/structure_factor.hpp"
#include "compare/contacts_compare.hpp"
#include "compare/sq_checked.hpp"
#include "compare/sq_compare.hpp"
#include "compare/sq_suite.hpp"
#include "compare/test_configurations.hpp"
#include "core/binning.hpp"
#include "core/errors.hpp"
#include "core/io/snapshot_io.hpp"
#include "fast/direct_sum.hpp"
#include "reference/structure_factor.hpp"

#include <fmt/format.h>
#include <numeric>
#include <numbers>
#include <omp.h>

using namespace jampack;
namespace bdata = boost::unit_test::data;

namespace {
const std::vector<compare::SqCase>& cases() {
  static const auto c = compare::standard_sq_cases();
  return c;
}
const double tols[] = {1e-3, 1e-6, 1e-9};
}  // namespace

BOOST_AUTO_TEST_SUITE(compare_sq)

BOOST_DATA_TEST_CASE(fast_agrees_with_direct_sum_within_tol_on_every_vector,
                     bdata::xrange(7) * bdata::make(tols), case_index, tol) {
  BOOST_REQUIRE(cases().size() == 7u);
  const auto& c = cases()[case_index];
  fast::SqOptions o;
  o.tol = tol;
  const auto r = compare::compare_sq(c.name, c.points, c.set, o);
  BOOST_TEST_MESSAGE(compare::format_comparison(r));
  BOOST_TEST(r.n_compared == c.set.size());
  BOOST_TEST(r.max_abs_error <= tol);
}

// Fixed upsampling factors: 1.25 (the low-memory option) and 3 (the automatic choice's other
// factor, taken where the grid is small next to the points; the standard cases mostly get 2).
const std::pair<double, double> fixed_upsampling_tols[] = {
    {1.25, 1e-3}, {1.25, 1e-5}, {3.0, 1e-3}, {3.0, 1e-6}, {3.0, 1e-9}};

BOOST_DATA_TEST_CASE(fixed_upsampling_factors_also_honour_tol,
                     bdata::xrange(7) * bdata::xrange(5), case_index, which) {
  const auto& c = cases()[case_index];
  const auto [sigma, tol] = fixed_upsampling_tols[which];
  fast::SqOptions o;
  o.tol = tol;
  o.upsampling = sigma;
  const auto r = compare::compare_sq(c.name, c.points, c.set, o);
  BOOST_TEST_MESSAGE(compare::format_comparison(r) << " (upsampling " << sigma << ")");
  BOOST_TEST(r.max_abs_error <= tol);
}

// Disordered cases (S <= ~4) reach 1e-11; a crystal with S = N = 512 cannot (rounding floor ~2e-11)
// and must refuse instead of returning values outside the bound.
BOOST_DATA_TEST_CASE(disordered_cases_reach_1e_11, bdata::make({0, 1, 5, 6}), case_index) {
  const auto& c = cases()[case_index];
  fast::SqOptions o;
  o.tol = 1e-11;
  const auto r = compare::compare_sq(c.name, c.points, c.set, o);
  BOOST_TEST_MESSAGE(compare::format_comparison(r));
  BOOST_TEST(r.max_abs_error <= 1e-11);
}

BOOST_AUTO_TEST_CASE(tolerance_below_rounding_floor_is_refused) {
  const auto& c = cases()[2];  // simple cubic 8^3, Bragg peaks S = 512
  fast::SqOptions o;
  o.tol = 1e-12;
  BOOST_CHECK_EXCEPTION(fast::structure_factor(c.points, c.set, o), NumericalError,
                        [](const NumericalError& e) {
                          // Refused either by the kernel-width cap or by the rounding floor; both
                          // messages point to the exact method.
                          return std::string(e.what()).find("--method reference") != std::string::npos;
                        });
}

// A real jammed packing replicated: S = m S_0 on the coarse lattice, and the aliased images are as
// coherent. 4^3 copies: every vector compared. 10^3 copies (N = 1e6): the plan must notice the
// coherent peaks (S_max far above the largest of M exponential values) and repeat with a tighter
// kernel; with the disordered bound alone a 2500-fold replica missed tol by up to 5x.
Snapshot jammed_packing() {
  return io::read_snapshot(std::string(JAMPACK_SOURCE_DIR) + "/tests/data/jam_N1000_mus0.3.data");
}

BOOST_DATA_TEST_CASE(replicated_jammed_packing_honours_tol, bdata::make({1e-3, 1e-6, 1e-9}), tol) {
  const Snapshot rep = compare::replicate(jammed_packing(), 4, 4, 4);
  const auto pts = fractional_points(rep.box, rep.particles);
  const auto set = half_space_vectors(rep.box, 1.5);
  fast::SqOptions o;
  o.tol = tol;
  const auto r = compare::compare_sq("jammed N1000 x 4^3", pts, set, o);
  BOOST_TEST_MESSAGE(compare::format_comparison(r) << " passes=" << r.report.passes);
  BOOST_TEST(r.max_abs_error <= tol);
}

BOOST_DATA_TEST_CASE(thousandfold_replica_gets_a_second_pass_and_honours_tol,
                     bdata::make({1e-3, 1e-6}), tol) {
  const Snapshot rep = compare::replicate(jammed_packing(), 10, 10, 10);
  const auto pts = fractional_points(rep.box, rep.particles);
  const auto set = half_space_vectors(rep.box, 2.0);
  fast::SqOptions o;
  o.tol = tol;
  const auto r = compare::compare_sq("jammed N1000 x 10^3", pts, set, o, 48);
  BOOST_TEST_MESSAGE(compare::format_comparison(r) << " passes=" << r.report.passes);
  BOOST_TEST(r.report.passes == 2);
  BOOST_TEST(r.max_abs_error <= tol);
}

// The spot check's direct sum (fast/direct_sum.hpp: vectorised, polynomial sin/cos, chunked
// partial sums) against the reference direct sum on every standard case and every vector:
// |dS| <= 1e-12 (1 + S) (F agrees to ~N 1e-16; justified in fast/direct_sum.hpp). And the same
// bits for 1 and 2 threads (the chunks, not the threads, fix the order of the sums).
BOOST_DATA_TEST_CASE(fast_direct_sum_agrees_with_the_reference_direct_sum, bdata::xrange(7),
                     case_index) {
  const auto& c = cases()[case_index];
  std::vector<std::size_t> all(c.set.size());
  std::iota(all.begin(), all.end(), 0);
  const auto S_ref = reference::structure_factor(c.points, c.set, all);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto S_one = fast::direct_structure_factor(c.points, c.set, all);
  omp_set_num_threads(2);
  const auto S_two = fast::direct_structure_factor(c.points, c.set, all);
  omp_set_num_threads(threads);
  double worst = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    worst = std::max(worst, std::abs(S_one[i] - S_ref[i]) / (1 + S_ref[i]));
    BOOST_TEST(S_one[i] == S_two[i]);
  }
  BOOST_TEST_MESSAGE(c.name << ": " << all.size() << " vectors, max |dS|/(1+S) = " << worst);
  BOOST_TEST(worst <= 1e-12);
}

BOOST_AUTO_TEST_CASE(spot_check_detects_a_wrong_value) {
  const auto& c = cases()[0];
  fast::SqOptions o;
  auto S = fast::structure_factor(c.points, c.set, o);
  // The largest S is always among the spot-check vectors (the top quarter); corrupt it.
  auto it = std::max_element(S.begin(), S.end());
  *it += 1e-3;
  const auto r = compare::spot_check_sq(c.points, c.set, S, 1e-6, 4);
  BOOST_TEST(!r.passed());
  BOOST_TEST(r.max_abs_error >= 9e-4);
}

// The production retry (compare/sq_checked.hpp, used by `jampack sq`): a spot check that reports
// a miss makes the plan repeat with the image bound raised by max(4, (2 err/tol)^2); the repeat
// is checked by the real direct sum; three misses end in NumericalError.
BOOST_AUTO_TEST_CASE(a_missed_spot_check_repeats_with_a_larger_image_bound) {
  const auto& c = cases()[0];
  fast::SqOptions o;
  o.tol = 1e-6;
  int calls = 0;
  std::vector<double> bounds;
  auto evaluate = [&](const fast::SqOptions& opt, fast::SqReport& rep) {
    bounds.push_back(opt.s_bound_guess);
    return fast::structure_factor(c.points, c.set, opt, &rep);
  };
  auto miss_once = [&](const std::vector<double>& S) {
    compare::SqComparison r = compare::spot_check_sq(c.points, c.set, S, o.tol, 8);
    if (calls++ == 0) r.max_abs_error = 3 * o.tol;  // as if the plan had missed by 3x
    return r;
  };
  const auto result = compare::checked_structure_factor(o, evaluate, miss_once);
  BOOST_TEST(result.attempts == 2);
  BOOST_REQUIRE(bounds.size() == 2u);
  BOOST_TEST(bounds[1] >= 36 * bounds[0]);  // (2 * 3)^2
  BOOST_TEST(result.report.s_bound >= bounds[1]);
  BOOST_TEST(result.check.passed());
  // The repeat is at least as accurate on every vector.
  const auto full = compare::compare_sq(c.name, c.points, c.set, o);
  BOOST_TEST(full.max_abs_error <= o.tol);
  auto always_miss = [&](const std::vector<double>&) {
    compare::SqComparison r;
    r.tol = o.tol;
    r.max_abs_error = 2 * o.tol;
    return r;
  };
  bounds.clear();
  try {
    compare::checked_structure_factor(o, evaluate, always_miss);
    BOOST_FAIL("no error after three misses");
  } catch (const NumericalError& e) {
    BOOST_TEST(std::string(e.what()).find("after 3 attempts") != std::string::npos);
  }
  BOOST_TEST(bounds.size() == 3u);
  BOOST_TEST(bounds[2] > bounds[1]);
}

// plan -> set points -> execute: two point sets in one box share the plan's vector set (built once)
// and each gets exactly the S of a compute of its own; a new box builds the set again; the fold
// merge happens inside (the folded vectors follow the unfolded ones).
BOOST_AUTO_TEST_CASE(a_structure_factor_plan_keeps_its_vectors_for_one_box_and_equals_compute) {
  compare::DenseConfigSpec spec;
  spec.n = 400;
  spec.tilt = 0.3;
  spec.seed = 11;
  const Snapshot a = compare::dense_random_spheres(spec);
  spec.seed = 12;
  const Snapshot b = compare::dense_random_spheres(spec);
  BOOST_REQUIRE(a.box.matrix() == b.box.matrix());
  BOOST_REQUIRE(a.particles.position != b.particles.position);
  for (const int fold : {1, 2}) {
    analysis::StructureFactorParams p;
    p.q_max = 6;
    p.fold = fold;
    p.threads = 1;
    const analysis::StructureFactor sf(p);
    analysis::StructureFactorPlan plan = sf.plan();
    const analysis::StructureFactorResult ra = plan.set_points(a.box, a.particles, "a").execute();
    const analysis::StructureFactorResult rb = plan.set_points(b.box, b.particles, "b").execute();
    BOOST_TEST(plan.vector_builds() == 1u);
    BOOST_TEST(ra.S == sf.compute(a.box, a.particles, "a").S);
    BOOST_TEST(rb.S == sf.compute(b.box, b.particles, "b").S);
    BOOST_TEST(ra.S != rb.S);
    BOOST_TEST(ra.check.n_compared > 0u);
    BOOST_TEST(ra.check.max_abs_error <= p.tol);
    if (fold > 1) {  // the sub-lattice part: vectors beyond q_max / fold, each a multiple of fold
      const QVectorSet& v = plan.vectors();
      std::size_t beyond = 0;
      for (std::size_t i = 0; i < v.size(); ++i)
        if (v.q_norm[i] > p.q_max / fold) {
          ++beyond;
          for (int c = 0; c < 3; ++c) BOOST_TEST(v.hkl[i][c] % fold == 0);
        }
      BOOST_TEST(beyond > 0u);
    }
    Snapshot c = a;
    c.box = Box::from_matrix(a.box.origin(), 1.1 * a.box.matrix());
    for (std::size_t k = 0; k < c.particles.position.size(); ++k)  // x' = o + 1.1 (x - o)
      c.particles.position[k] = a.box.origin()(k % 3) + 1.1 * (a.particles.position[k] - a.box.origin()(k % 3));
    plan.set_points(c.box, c.particles, "c");
    BOOST_TEST(plan.vector_builds() == 2u);
  }
}

// The shipped jammed frictional packing (cases/packings/iro_mus0.3_N3e5.h5: N = 3e5, mu_s = 0.3, the
// default protocol jammed to P = 1e-5; RESULTS.md "The jammed prepeak at N = 3e5") holds the
// paper's result: S(q) has an interior maximum in q sigma in [0.1, 0.63], above the lowest shell and
// more than 4 standard errors above the flat S of q sigma in [0.65, 1.0], its neighbour more than 5.
BOOST_AUTO_TEST_CASE(the_shipped_jammed_frictional_packing_has_a_low_q_prepeak) {
  const Snapshot s = io::read_snapshot(std::string(JAMPACK_SOURCE_DIR) + "/cases/packings/iro_mus0.3_N3e5.h5");
  BOOST_REQUIRE_EQUAL(s.particles.size(), 300000u);
  double volume = 0;
  for (double r : s.particles.radius) volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  BOOST_TEST(volume / s.box.volume() == 0.593108, boost::test_tools::tolerance(1e-5));
  analysis::StructureFactorParams p;
  p.q_max = 1.0;
  p.tol = 1e-6;
  const analysis::StructureFactorResult r = analysis::StructureFactor(p).compute(s.box, s.particles, "iro");
  std::size_t peak = 0;
  double flat = 0, most_sem_above = 0;
  long flat_bins = 0;
  for (std::size_t k = 0; k < r.bins.size(); ++k) {
    const SqBin& b = r.bins[k];
    if (b.q_mean >= 0.1 && b.q_mean <= 0.63 && b.S_mean > r.bins[peak].S_mean) peak = k;
    if (b.q_mean >= 0.65 && b.q_mean <= 1.0) flat += b.S_mean, ++flat_bins;
  }
  BOOST_REQUIRE(flat_bins > 0);
  flat /= static_cast<double>(flat_bins);
  for (const SqBin& b : r.bins)
    if (b.q_mean >= 0.1 && b.q_mean <= 0.63 && b.S_sem > 0) most_sem_above = std::max(most_sem_above, (b.S_mean - flat) / b.S_sem);
  const SqBin& top = r.bins[peak];
  BOOST_TEST_MESSAGE(fmt::format("prepeak bin q = {:.3f}: S = {:.4f} +- {:.4f}; lowest shell q = {:.3f}: S = {:.4f}; "
                                 "flat S (q 0.65-1.0) = {:.4f}", top.q_mean, top.S_mean, top.S_sem, r.bins[0].q_mean,
                                 r.bins[0].S_mean, flat));
  BOOST_TEST(peak > 0u);  // an interior maximum: the lowest shell lies below it
  BOOST_TEST(top.q_mean > 0.15);
  BOOST_TEST(top.q_mean < 0.4);
  BOOST_TEST(top.S_mean - flat > 4 * top.S_sem);
  BOOST_TEST(most_sem_above > 5);
}

BOOST_AUTO_TEST_SUITE_END()
