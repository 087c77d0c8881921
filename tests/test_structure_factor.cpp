// S(q): analytic values and invariances, asserted for both kernels (reference and fast).
#define BOOST_TEST_MODULE structure_factor
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <set>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <map>
#include <numbers>
#include <random>

#include "compare/test_configurations.hpp"
#include "core/binning.hpp"
#include "core/errors.hpp"
#include "fast/sincos_turns.hpp"
#include "fast/structure_factor.hpp"
#include "reference/structure_factor.hpp"

using namespace jampack;
namespace bdata = boost::unit_test::data;

namespace {

constexpr double fast_tol = 1e-9;  // absolute, per S value; asserted below with this bound

std::vector<double> compute(const std::string& method, const FractionalPoints& p,
                            const QVectorSet& set) {
  if (method == "reference") return reference::structure_factor(p, set);
  fast::SqOptions o;
  o.tol = fast_tol;
  return fast::structure_factor(p, set, o);
}

// Allowed deviation from an exact value: rounding for the direct sum, tol for the fast method.
double allowed(const std::string& method, double exact) {
  return method == "reference" ? 1e-10 * (1 + std::abs(exact)) : fast_tol;
}

const char* methods[] = {"reference", "fast"};

Snapshot two_particles(const Box& box, const Eigen::Vector3d& r1, const Eigen::Vector3d& r2) {
  Snapshot s;
  s.box = box;
  s.particles.resize(2);
  for (int a = 0; a < 3; ++a) {
    s.particles.position[a] = r1(a);
    s.particles.position[3 + a] = r2(a);
  }
  return s;
}

// int_a^b f(t) cos(2 pi xi t) dt by GSL's adaptive Gauss-Kronrod (61 points), to rel. error `rel`.
template <typename F>
double cosine_transform_piece(const F& f, double xi, double a, double b, double rel) {
  struct Params {
    const F* f;
    double xi;
  } params{&f, xi};
  gsl_function g;
  g.function = [](double t, void* v) {
    auto* q = static_cast<Params*>(v);
    return (*q->f)(t) * std::cos(2 * std::numbers::pi * q->xi * t);
  };
  g.params = &params;
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(2000);
  double r, err;
  gsl_integration_qag(&g, a, b, 0, rel, 2000, GSL_INTEG_GAUSS61, ws, &r, &err);
  gsl_integration_workspace_free(ws);
  return r;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(structure_factor)

BOOST_DATA_TEST_CASE(one_particle_has_S_equal_one, bdata::make(methods), method) {
  const Box box = Box::from_lammps(0, 5, 0, 6, 0, 7, 1, -2, 2);
  Snapshot s = two_particles(box, {1.1, 2.2, 3.3}, {0, 0, 0});
  s.particles.position.resize(3);
  s.particles.id.resize(1);
  s.particles.type.resize(1);
  const auto set = half_space_vectors(box, 6.0);
  const auto S = compute(method, fractional_points(box, s.particles), set);
  for (double v : S) BOOST_TEST(std::abs(v - 1.0) <= allowed(method, 1.0));
}

BOOST_DATA_TEST_CASE(two_particles_give_one_plus_cos_q_dot_d, bdata::make(methods), method) {
  const Box box = Box::from_lammps(-1, 6, 0, 5, 2, 10, 2.5, 1.0, -2.0);
  const Eigen::Vector3d r1(0.3, 4.9, 2.1), r2(5.8, 0.2, 9.7);  // across boundaries
  const Snapshot s = two_particles(box, r1, r2);
  const auto set = half_space_vectors(box, 7.0);
  BOOST_REQUIRE(set.size() > 500);
  const auto S = compute(method, fractional_points(box, s.particles), set);
  const Eigen::Vector3d d = r2 - r1;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const double exact = 1 + std::cos(set.q[i].dot(d));
    BOOST_TEST(std::abs(S[i] - exact) <= allowed(method, exact));
  }
}

BOOST_DATA_TEST_CASE(simple_cubic_crystal_has_bragg_peaks_N_and_zero_elsewhere,
                     bdata::make(methods), method) {
  const int m = 6;
  const Snapshot s = compare::simple_cubic(m, 1.0, {0.05, -0.1, 0.2});
  const double N = m * m * m;
  const auto set = half_space_vectors(s.box, 15.0);
  const auto S = compute(method, fractional_points(s.box, s.particles), set);
  int bragg = 0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const auto& h = set.hkl[i];
    const bool on_bragg = h[0] % m == 0 && h[1] % m == 0 && h[2] % m == 0;
    const double exact = on_bragg ? N : 0.0;
    bragg += on_bragg;
    BOOST_TEST(std::abs(S[i] - exact) <= allowed(method, exact) * (method == "fast" ? 1 : N));
  }
  // |q| <= 15 < 2 pi sqrt(6) holds the (100), (110), (111), (200), (210) families:
  // 3 + 6 + 4 + 3 + 12 half-space vectors.
  BOOST_TEST(bragg == 28);
}

BOOST_DATA_TEST_CASE(replicated_configuration_scales_by_copies_on_coarse_lattice,
                     bdata::make(methods), method) {
  const Snapshot base =
      compare::random_configuration(40, Box::from_lammps(0, 4, 0, 4.5, 0, 5, 1, 0.5, -1), 11);
  const Snapshot rep = compare::replicate(base, 2, 3, 2);
  const auto set = half_space_vectors(rep.box, 6.0);
  const auto S = compute(method, fractional_points(rep.box, rep.particles), set);
  const auto set0 = half_space_vectors(base.box, 6.0);
  const auto S0 = reference::structure_factor(fractional_points(base.box, base.particles), set0);
  std::map<std::array<int, 3>, double> s0;
  for (std::size_t i = 0; i < set0.size(); ++i) s0[set0.hkl[i]] = S0[i];
  int coarse = 0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const auto& h = set.hkl[i];
    if (h[0] % 2 == 0 && h[1] % 3 == 0 && h[2] % 2 == 0) {
      const double exact = 12 * s0.at({h[0] / 2, h[1] / 3, h[2] / 2});
      BOOST_TEST(std::abs(S[i] - exact) <= allowed(method, exact) * (method == "fast" ? 1 : 10));
      ++coarse;
    } else {
      BOOST_TEST(std::abs(S[i]) <= allowed(method, 0.0) * (method == "fast" ? 1 : 10));
    }
  }
  BOOST_TEST(coarse > 20);
}

BOOST_DATA_TEST_CASE(translation_and_rewrapping_leave_S_unchanged, bdata::make(methods), method) {
  const Box box = Box::from_lammps(0, 9, 0, 8, 0, 10, -4, 3, 2);
  Snapshot s = compare::random_configuration(500, box, 5);
  const auto set = half_space_vectors(box, 5.0);
  const auto S = compute(method, fractional_points(box, s.particles), set);
  Snapshot t = s;
  const Eigen::Vector3d shift(3.7, -11.2, 25.9);
  for (std::size_t i = 0; i < t.particles.size(); ++i) {
    // Translate, then add a different lattice vector to every particle (unwrapped coordinates).
    const Eigen::Vector3d n(static_cast<double>(i % 3) - 1, static_cast<double>(i % 5) - 2, 7.0);
    const Eigen::Vector3d lattice = box.matrix() * n;
    for (int a = 0; a < 3; ++a) t.particles.position[3 * i + a] += shift(a) + lattice(a);
  }
  const auto St = compute(method, fractional_points(box, t.particles), set);
  for (std::size_t i = 0; i < set.size(); ++i)
    BOOST_TEST(std::abs(S[i] - St[i]) <= 2 * allowed(method, S[i]));
}

BOOST_DATA_TEST_CASE(same_crystal_in_equivalent_tilted_box_gives_same_S_at_same_q,
                     bdata::make(methods), method) {
  const Snapshot s = compare::random_configuration(300, Box::from_lammps(0, 6, 0, 7, 0, 6), 9);
  const Snapshot t = compare::retilt(s, 1, -1, 1);  // H' = H U: same periodic point set
  const auto set = half_space_vectors(s.box, 5.0);
  const auto set_t = half_space_vectors(t.box, 5.0);
  BOOST_TEST(set.size() == set_t.size());
  const auto S = compute(method, fractional_points(s.box, s.particles), set);
  const auto St = compute(method, fractional_points(t.box, t.particles), set_t);
  // Match vectors by Cartesian q (both sets are the same lattice points; half spaces may differ
  // in sign, S(q) = S(-q)).
  std::map<std::array<long, 3>, double> by_q;
  auto key = [](const Eigen::Vector3d& q) {
    Eigen::Vector3d c = q;
    if (c(0) < -1e-9 || (std::abs(c(0)) < 1e-9 && (c(1) < -1e-9 || (std::abs(c(1)) < 1e-9 && c(2) < 0))))
      c = -c;
    return std::array<long, 3>{std::lround(c(0) * 1e6), std::lround(c(1) * 1e6),
                               std::lround(c(2) * 1e6)};
  };
  for (std::size_t i = 0; i < set.size(); ++i) by_q[key(set.q[i])] = S[i];
  std::size_t matched = 0;
  for (std::size_t i = 0; i < set_t.size(); ++i) {
    const auto it = by_q.find(key(set_t.q[i]));
    if (it == by_q.end()) continue;
    ++matched;
    BOOST_TEST(std::abs(St[i] - it->second) <= 2 * allowed(method, it->second));
  }
  BOOST_TEST(matched == set.size());
}

BOOST_DATA_TEST_CASE(two_d_variant_ignores_z_and_uses_in_plane_lattice, bdata::make(methods),
                     method) {
  const Box box = Box::from_lammps(0, 8, 0, 6, 0, 20, 2.0, 0, 0);
  Snapshot s = two_particles(box, {1.0, 1.0, 3.0}, {6.5, 4.0, 17.0});
  const auto set = half_space_vectors(box, 9.0, 2);
  for (const auto& q : set.q) BOOST_TEST(q(2) == 0.0);
  const auto S = compute(method, fractional_points(box, s.particles, 2), set);
  const Eigen::Vector3d d(5.5, 3.0, 0.0);
  for (std::size_t i = 0; i < set.size(); ++i) {
    const double exact = 1 + std::cos(set.q[i].dot(d));
    BOOST_TEST(std::abs(S[i] - exact) <= allowed(method, exact));
  }
  // The slab 0 <= z < 10 keeps one particle only: S = 1.
  const auto S1 = compute(method, fractional_points(box, s.particles, 2, 0.0, 10.0), set);
  for (double v : S1) BOOST_TEST(std::abs(v - 1.0) <= allowed(method, 1.0));
}

// sin(2 pi t), cos(2 pi t) of the spot check's direct sum (fast/sincos_turns.hpp) against
// long-double sinl/cosl of the exactly reduced angle: within 4e-16 absolute over random turns in
// [-1000, 1000], the octant edges k/8 and the half-integers, where the quadrant selects switch.
BOOST_AUTO_TEST_CASE(polynomial_sincos_in_turns_is_accurate_to_a_few_ulp) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> turns(-1000.0, 1000.0);
  std::vector<double> ts;
  for (int i = 0; i < 1000000; ++i) ts.push_back(turns(rng));
  for (int k = -40; k <= 40; ++k)
    for (double e : {0.0, 1e-17, -1e-17, 1e-9, -1e-9}) ts.push_back(k / 8.0 + e);
  double worst = 0;
  for (double t : ts) {
    double sn, cs;
    fast::sincos_turns(t, sn, cs);
    const long double r = static_cast<long double>(t) - std::nearbyint(static_cast<long double>(t));
    const long double phase = 2 * std::numbers::pi_v<long double> * r;
    worst = std::max({worst, static_cast<double>(std::fabs(sn - std::sin(phase))),
                      static_cast<double>(std::fabs(cs - std::cos(phase)))});
  }
  BOOST_TEST_MESSAGE("max |error| of sincos_turns: " << worst);
  BOOST_TEST(worst <= 4e-16);
}

BOOST_AUTO_TEST_CASE(folded_vectors_equal_the_unfolded_values) {
  const Box box = Box::from_lammps(0, 10, 0, 9, 0, 11, 2, -1, 3);
  const Snapshot s = compare::random_configuration(1500, box, 13);
  const auto pts = fractional_points(box, s.particles);
  const auto folded = half_space_vectors(box, 12.0, 3, 4);
  for (const auto& h : folded.hkl)
    for (int a = 0; a < 3; ++a) BOOST_TEST(h[a] % 4 == 0);
  fast::SqOptions o;
  o.tol = 1e-8;
  const auto Sf = fast::structure_factor(pts, folded, o);
  const auto Sr = reference::structure_factor(pts, folded);
  for (std::size_t i = 0; i < folded.size(); ++i) BOOST_TEST(std::abs(Sf[i] - Sr[i]) <= 1e-8);
}

BOOST_AUTO_TEST_CASE(vector_set_is_the_half_space_of_all_lattice_vectors_below_qmax) {
  const Box box = Box::from_lammps(0, 7, 0, 6, 0, 8, 3, -3, 2.5);
  const double q_max = 6.0;
  const auto set = half_space_vectors(box, q_max);
  // Brute force over a generous index cube: every nonzero vector with |q| <= q_max appears once,
  // either itself or its negative.
  std::size_t count = 0;
  for (int h = -30; h <= 30; ++h)
    for (int k = -30; k <= 30; ++k)
      for (int l = -30; l <= 30; ++l)
        if ((h || k || l) && box.wavevector(h, k, l).norm() <= q_max) ++count;
  BOOST_TEST(2 * set.size() == count);
  for (std::size_t i = 0; i < set.size(); ++i) {
    const auto& h = set.hkl[i];
    BOOST_TEST((h[0] > 0 || (h[0] == 0 && (h[1] > 0 || (h[1] == 0 && h[2] > 0)))));
    BOOST_TEST(set.q_norm[i] <= q_max);
    BOOST_TEST(set.q_norm[i] > 0);
    if (i) BOOST_TEST(set.q_norm[i] >= set.q_norm[i - 1]);
  }
}

BOOST_AUTO_TEST_CASE(bins_report_mean_q_mean_S_sem_and_full_lattice_counts) {
  const Box box = Box::from_lammps(0, 10, 0, 10, 0, 10);
  const auto set = half_space_vectors(box, 1.5);  // below the (211) shell at sqrt6 dq = 1.539
  std::vector<double> S(set.size());
  for (std::size_t i = 0; i < S.size(); ++i) S[i] = set.q_norm[i];  // S = |q|
  const double dq = 2 * std::numbers::pi / 10;
  BOOST_TEST(default_bin_width(box, 3) == dq);
  const auto bins = bin_by_q(set, S, dq);
  long total = 0;
  for (const auto& b : bins) {
    BOOST_TEST(b.S_mean == b.q_mean, boost::test_tools::tolerance(1e-14));
    total += b.n_vectors;
  }
  BOOST_TEST(total == 2 * static_cast<long>(set.size()));
  // Bins are centred on multiples of dq. Bin 1 = [dq/2, 3dq/2): the (100) shell at dq (6 vectors)
  // and the (110) shell at sqrt2 dq (12 vectors).
  BOOST_TEST(bins[0].n_vectors == 18);
  BOOST_TEST(bins[0].q_mean == (6 + 12 * std::sqrt(2.0)) * dq / 18,
             boost::test_tools::tolerance(1e-14));
  // S = |q|: sem = std over the 9 independent vectors / 3.
  const double m = (3 + 6 * std::sqrt(2.0)) / 9, d1 = 1 - m, d2 = std::sqrt(2.0) - m;
  BOOST_TEST(bins[0].S_sem == dq * std::sqrt((3 * d1 * d1 + 6 * d2 * d2) / 8 / 9),
             boost::test_tools::tolerance(1e-12));
  // Bin 2 = [3dq/2, 5dq/2): (111) sqrt3, (200) 2, (210) sqrt5: 8 + 6 + 24 vectors.
  BOOST_REQUIRE(bins.size() == 2u);
  BOOST_TEST(bins[1].n_vectors == 38);
}

BOOST_AUTO_TEST_CASE(fast_method_is_bitwise_identical_for_one_and_two_threads) {
  const Box box = Box::from_lammps(0, 20, 0, 18, 0, 22, 5, -4, 3);
  const Snapshot s = compare::random_configuration(20000, box, 17);
  const auto pts = fractional_points(box, s.particles);
  const auto set = half_space_vectors(box, 6.0);
  fast::SqOptions o;
  o.threads = 1;
  const auto S1 = fast::structure_factor(pts, set, o);
  o.threads = 2;
  const auto S2 = fast::structure_factor(pts, set, o);
  BOOST_REQUIRE(S1.size() == S2.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < S1.size(); ++i) differing += S1[i] != S2[i];
  BOOST_TEST(differing == 0u);
}

BOOST_AUTO_TEST_CASE(es_kernel_fourier_transform_matches_adaptive_quadrature) {
  gsl_set_error_handler_off();
  for (int w : {4, 8, 12, 16}) {
    const fast::EsKernel k = fast::EsKernel::for_tolerance(std::pow(10.0, -(w - 1)), 2.0);
    BOOST_TEST(k.width == w);
    for (double xi : {0.0, 0.1, 0.2, 0.25, 0.4}) {
      const double r = cosine_transform_piece([&k](double t) { return k.value(t); }, xi, 0,
                                              0.5 * w, 1e-12);
      BOOST_TEST(std::abs(k.fourier(xi) - 2 * r) <= 1e-11 * std::abs(2 * r));
    }
  }
}

// The spreader's piecewise polynomial: within 0.1 e^-beta (or 1e-14) of phi inside, within
// 2 e^-beta on the two edge intervals (the sqrt edge), for every width at both upsamplings; its
// own Fourier transform agrees with adaptive quadrature of the polynomial, and with phi_hat to
// the edge error (the difference is what the deconvolution by the polynomial's transform removes).
BOOST_AUTO_TEST_CASE(piecewise_polynomial_kernel_reproduces_phi_and_its_transform) {
  gsl_set_error_handler_off();
  for (double sigma : {2.0, 1.25, 4.0}) {
    for (int w = 2; w <= fast::EsKernel::max_width; ++w) {
      fast::EsKernel k;
      k.width = w;
      k.upsampling = sigma;
      k.beta = sigma == 2.0 ? 2.30 * w : 0.97 * std::numbers::pi * (1 - 1 / (2 * sigma)) * w;
      const fast::EsPolynomial p = fast::EsPolynomial::fit(k);
      BOOST_TEST_CONTEXT("sigma " << sigma << " w " << w << " degree " << p.degree) {
        BOOST_TEST(p.degree <= 16);  // the spreader's compile-time cap (max_spread_degree)
        const double eb = std::exp(-k.beta);
        double inside = 0, edge = 0;
        for (int i = 0; i <= 20000; ++i) {
          const double t = -0.5 * w + w * (i + 0.5) / 20001.0;  // never on an interval end
          const double e = std::abs(p.value(t) - k.value(t));
          double& slot = std::abs(t) < 0.5 * w - 1 ? inside : edge;
          slot = std::max(slot, e);
        }
        BOOST_TEST(inside <= std::max(0.1 * eb, 1e-14) * 1.01);
        BOOST_TEST(edge <= 2 * eb * 1.01);
        BOOST_TEST(p.value(0.5 * w + 1e-9) == 0.0);
        BOOST_TEST(p.value(-0.5 * w - 1e-9) == 0.0);
        for (double xi : {0.0, 0.13, 0.25, 0.4}) {
          double total = 0;
          for (int c = 0; c < w; ++c)  // per interval: the polynomial pieces join with jumps
            total += cosine_transform_piece([&p](double t) { return p.value(t); }, xi,
                                            c - 0.5 * w, c + 1 - 0.5 * w, 1e-13);
          BOOST_TEST(std::abs(p.fourier(xi) - total) <= 1e-12 * std::abs(total));
          BOOST_TEST(std::abs(p.fourier(xi) - k.fourier(xi)) <= 2 * 2 * eb + 1e-14 * w);
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(too_large_a_grid_is_refused_before_allocation_with_suggestions) {
  const Box box = Box::from_lammps(0, 400, 0, 400, 0, 400);
  const auto set = half_space_vectors(box, 0.9);
  fast::SqOptions o;
  o.memory_limit_gb = 0.01;
  FractionalPoints pts;
  pts.s = {0.1, 0.2, 0.3};
  try {
    fast::structure_factor(pts, set, o);
    BOOST_FAIL("expected ResourceError");
  } catch (const ResourceError& e) {
    const std::string m = e.what();
    BOOST_TEST(m.find("--qmax") != std::string::npos);
    BOOST_TEST(m.find("--fold") != std::string::npos);
    BOOST_TEST(m.find("1.25") != std::string::npos);
  }
}

// Upsampling 4 (and 3) fits kernel polynomials of higher degree than upsampling 2 at most widths,
// so it runs the spreader's generic degree-16 instances (zero-padded coefficients); they must meet
// tol as the tuned ones do. Also a tilted box and 1.25, whose degrees are lower than the table's.
BOOST_AUTO_TEST_CASE(every_spreader_instance_meets_tol_against_the_direct_sum) {
  const Box box = Box::from_lammps(0, 7, 0, 8, 0, 9, 2.5, -3.0, 4.0);
  const Snapshot snap = compare::random_configuration(400, box, 11);
  const FractionalPoints pts = fractional_points(snap.box, snap.particles);
  const auto set = half_space_vectors(snap.box, 4.0);
  const std::vector<double> S_ref = reference::structure_factor(pts, set);
  for (double sigma : {4.0, 3.0, 1.25}) {
    for (double tol : {1e-1, 1e-2, 1e-4, 1e-6}) {
      fast::SqOptions o;
      o.tol = tol;
      o.upsampling = sigma;
      fast::SqReport rep;
      const std::vector<double> S = fast::structure_factor(pts, set, o, &rep);
      double worst = 0;
      for (std::size_t i = 0; i < S.size(); ++i) worst = std::max(worst, std::abs(S[i] - S_ref[i]));
      BOOST_TEST_CONTEXT("upsampling " << sigma << " tol " << tol << " w " << rep.kernel.width
                                       << " degree " << rep.kernel_degree) {
        BOOST_TEST(worst <= tol);
      }
    }
  }
}

// The spreader groups points by runs of G x cells (G = 8 up to w = 9, 4 for w = 10-13, 2 for 14-15,
// 1 for 16: aligned or unaligned row vectors, one or more row chunks per plane). Every width 2..16,
// in 3D and in 2D, meets tol against the direct sum; the (upsampling, tol) pairs are chosen so that
// together they reach every width, which the test checks too. These 300 points leave most groups
// with one point; the next test packs hundreds into each.
BOOST_AUTO_TEST_CASE(every_kernel_width_and_point_grouping_meets_tol_in_3d_and_2d) {
  const Box box = Box::from_lammps(0, 7, 0, 8, 0, 9, 2.5, -3.0, 4.0);
  const Snapshot snap = compare::random_configuration(300, box, 23);
  for (int dims : {3, 2}) {
    // (2D: q_z = 0 on the in-plane lattice, all particles as one slab.)
    const FractionalPoints pts = fractional_points(snap.box, snap.particles, dims);
    const QVectorSet set = half_space_vectors(snap.box, dims == 3 ? 3.0 : 6.0, dims);
    const std::vector<double> S_ref = reference::structure_factor(pts, set);
    std::set<int> widths;
    for (double sigma : {2.0, 1.25, 1.1}) {
      for (int w = 2; w <= 16; ++w) {
        fast::SqOptions o;
        o.upsampling = sigma;
        o.tol = std::pow(10.0, 3 - w);  // sigma 2: eps_k = tol / 32 selects width w
        fast::SqReport rep;
        std::vector<double> S;
        try {
          S = fast::structure_factor(pts, set, o, &rep);
        } catch (const NumericalError&) {
          continue;  // below the rounding floor or beyond the width-16 kernel: refused, tested elsewhere
        }
        widths.insert(rep.kernel.width);
        double worst = 0;
        for (std::size_t i = 0; i < S.size(); ++i) worst = std::max(worst, std::abs(S[i] - S_ref[i]));
        BOOST_TEST_CONTEXT(dims << "D upsampling " << sigma << " tol " << o.tol << " w "
                                << rep.kernel.width) {
          BOOST_TEST(worst <= o.tol);
        }
      }
    }
    std::string found;
    for (int w : widths) found += " " + std::to_string(w);
    BOOST_TEST_MESSAGE(dims << "D widths reached:" << found);
    for (int w = 2; w <= 16; ++w) BOOST_TEST_CONTEXT(dims << "D width " << w) { BOOST_TEST(widths.count(w) == 1u); }
  }
}

// Slabs are cut from whole bin layers (fast/structure_factor.cpp, sort_points). A grid whose
// length along the slab axis leaves a partial last layer of fewer than w - 1 cells (50 = 3 x 16
// + 2, 54 = 3 x 16 + 6) once made that layer a slab of its own: slab K - 2 then wrote through it,
// periodically, into slab 0 of the same parity while another thread spread slab 0 (lost updates,
// errors of up to 15 tol). Two threads must give the one-thread bits, run after run, and meet tol.
// (16 is the spreader's bin layer, bin_cells_z, internal to fast/structure_factor.cpp.)
BOOST_AUTO_TEST_CASE(a_partial_last_bin_layer_spreads_without_races) {
  fast::SqOptions o;
  o.tol = 1e-6;
  o.upsampling = 2;
  bool found = false;
  for (double lz = 10.0; lz <= 16.0 && !found; lz += 0.125) {
    const Box box = Box::from_lammps(0, 9, 0, 8, 0, lz, 1.5, -1.0, 2.0);
    const Snapshot snap = compare::random_configuration(6000, box, 41);
    const FractionalPoints pts = fractional_points(box, snap.particles);
    const QVectorSet set = half_space_vectors(box, 6.0);
    o.threads = 1;
    fast::SqReport rep;
    const std::vector<double> S1 = fast::structure_factor(pts, set, o, &rep);
    const long n3 = rep.grid[2], partial = n3 % 16;
    if (n3 / 16 < 3 || partial == 0 || partial >= rep.kernel.width - 1) continue;
    found = true;
    BOOST_TEST_CONTEXT("grid " << rep.grid[0] << "x" << rep.grid[1] << "x" << n3 << " w "
                               << rep.kernel.width) {
      o.threads = 2;
      for (int run = 0; run < 4; ++run) {
        const std::vector<double> S2 = fast::structure_factor(pts, set, o);
        std::size_t differing = 0;
        for (std::size_t i = 0; i < S1.size(); ++i) differing += S1[i] != S2[i];
        BOOST_TEST(differing == 0u);
      }
      const std::vector<double> S_ref = reference::structure_factor(pts, set);
      double worst = 0;
      for (std::size_t i = 0; i < S1.size(); ++i) worst = std::max(worst, std::abs(S1[i] - S_ref[i]));
      BOOST_TEST(worst <= o.tol);
    }
  }
  BOOST_TEST(found);  // the scan reaches a grid of 50 or 54 cells along z
}

// Dense points (11-460 per fine cell at q_max 1.5: groups of tens to thousands, in several batches of
// up to 32, kernels evaluated two at a time with an odd one left over) meet tol in 3D and 2D.
BOOST_AUTO_TEST_CASE(dense_groups_spread_in_batches_meet_tol) {
  const Box box = Box::from_lammps(0, 7, 0, 8, 0, 9, 2.5, -3.0, 4.0);
  const Snapshot snap = compare::random_configuration(150001, box, 29);
  for (int dims : {3, 2}) {
    const FractionalPoints pts = fractional_points(snap.box, snap.particles, dims);
    const QVectorSet set = half_space_vectors(snap.box, 1.5, dims);
    const std::vector<double> S_ref = reference::structure_factor(pts, set);
    for (double tol : {1e-6, 1e-9}) {
      fast::SqOptions o;
      o.tol = tol;
      o.upsampling = 2;
      fast::SqReport rep;
      const std::vector<double> S = fast::structure_factor(pts, set, o, &rep);
      double worst = 0;
      for (std::size_t i = 0; i < S.size(); ++i) worst = std::max(worst, std::abs(S[i] - S_ref[i]));
      const double cells = double(rep.grid[0]) * rep.grid[1] * rep.grid[2];
      BOOST_TEST_CONTEXT(dims << "D tol " << tol << " w " << rep.kernel.width << " points per cell "
                              << pts.size() / cells) {
        BOOST_TEST(pts.size() / cells > 32.0 / (rep.kernel.width <= 9 ? 8 : 4));  // > 1 batch per group
        BOOST_TEST(worst <= tol);
      }
    }
  }
}

// The aliasing error that sets the width at sigma != 2 (EsPolynomial::aliasing_error) falls by
// about a decade per unit of width at sigma = 2 (FINUFFT's rule: eps ~ 10^-(w-1)), faster at
// sigma = 3, and is smaller at sigma = 3 than at 2 for every width; the ratio to FINUFFT's
// nominal eps stays within [0.1, 10] at sigma = 2 (measured 0.8-7 for w = 5..12).
BOOST_AUTO_TEST_CASE(kernel_aliasing_error_falls_with_width_and_upsampling) {
  double previous_2 = 1, previous_3 = 1;
  for (int w = 4; w <= 12; ++w) {
    const double e2 = fast::EsPolynomial::fit(fast::EsKernel::with_width(w, 2.0)).aliasing_error(2.0);
    const double e3 = fast::EsPolynomial::fit(fast::EsKernel::with_width(w, 3.0)).aliasing_error(3.0);
    BOOST_TEST_CONTEXT("w " << w << " sigma-2 error " << e2 << " sigma-3 error " << e3) {
      BOOST_TEST(e2 < previous_2);
      BOOST_TEST(e3 < previous_3);
      BOOST_TEST(e3 < e2);
      if (w >= 5) {
        BOOST_TEST(e2 / std::pow(10.0, -(w - 1)) > 0.1);
        BOOST_TEST(e2 / std::pow(10.0, -(w - 1)) < 10.0);
      }
    }
    previous_2 = e2;
    previous_3 = e3;
  }
}

// Automatic upsampling (SqOptions::upsampling = 0): sigma = 3 (narrower kernel on a larger grid)
// where the points outweigh the grid, sigma = 2 where the grid dominates; either way within tol
// of the direct sum.
BOOST_AUTO_TEST_CASE(automatic_upsampling_picks_the_cheaper_plan_and_meets_tol) {
  struct Scene {
    std::size_t n;
    double q_max;
    double expected_sigma;
  };
  // Box 25^3: N = 1e5 at q <= 1 has an 18^3 grid at sigma 2, 17 points per cell (points dominate:
  // w = 8 on 22^3 instead of w = 9, ~20% cheaper by plan_cost); N = 500 at q <= 4 a 66^3 one (the
  // sigma-3 grid would cost several times the whole sigma-2 plan). (N = 2e4 at q <= 1.5, 1.4
  // points per cell at sigma 2, took sigma 3 before the grouped spreader; plan_cost now says
  // sigma 2, and so do the timings at such densities, BENCHMARKS.md.)
  for (const Scene sc : {Scene{100000, 1.0, 3.0}, Scene{500, 4.0, 2.0}}) {
    const Box box = Box::from_lammps(0, 25, 0, 25, 0, 25, 1.5, -2.0, 0.5);
    const Snapshot snap = compare::random_configuration(sc.n, box, 5);
    const FractionalPoints pts = fractional_points(snap.box, snap.particles);
    const auto set = half_space_vectors(snap.box, sc.q_max);
    const std::vector<double> S_ref = reference::structure_factor(pts, set);
    fast::SqOptions o;
    o.tol = 1e-6;
    BOOST_REQUIRE(o.upsampling == 0.0);  // automatic is the default
    fast::SqReport rep;
    const std::vector<double> S = fast::structure_factor(pts, set, o, &rep);
    double worst = 0;
    for (std::size_t i = 0; i < S.size(); ++i) worst = std::max(worst, std::abs(S[i] - S_ref[i]));
    BOOST_TEST_CONTEXT("N " << sc.n << " q_max " << sc.q_max << ": " << rep.summary()) {
      BOOST_TEST(rep.kernel.upsampling == sc.expected_sigma);
      BOOST_TEST(worst <= o.tol);
    }
  }
}

BOOST_AUTO_TEST_CASE(unwrapped_or_nan_fractional_coordinates_are_refused) {
  const Box box = Box::from_lammps(0, 10, 0, 10, 0, 10);
  const auto set = half_space_vectors(box, 2.0);
  for (double bad : {1.0, -0.25, 1.5, std::nan("")}) {
    FractionalPoints pts;
    pts.s = {0.1, 0.2, 0.3, 0.4, bad, 0.6};
    try {
      fast::structure_factor(pts, set, fast::SqOptions{});
      BOOST_FAIL("expected InputError for s = " << bad);
    } catch (const InputError& e) {
      BOOST_TEST(std::string(e.what()).find("[0, 1)") != std::string::npos);
    }
  }
}

BOOST_AUTO_TEST_CASE(unreachable_tolerance_is_refused_naming_the_floor) {
  BOOST_CHECK_THROW(fast::EsKernel::for_tolerance(1e-14, 1.25), NumericalError);
  BOOST_CHECK_THROW(fast::EsKernel::for_tolerance(1e-20, 2.0), NumericalError);
  BOOST_CHECK_THROW(fast::EsKernel::for_tolerance(1e-6, 1.0), InputError);
  BOOST_CHECK_THROW(half_space_vectors(Box(), -1.0), InputError);
}

BOOST_AUTO_TEST_SUITE_END()
