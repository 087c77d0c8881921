// The granular law for one contact, fast (fast/contact_law.hpp, contact_response: select form,
// reciprocals, the body of the pair batch loop and of the wall kernel) against the reference
// (reference/contact_law.hpp, contact_law: branches and divisions), on the same contact states:
// every law of compare::standard_laws(), pair-like and wall-like geometry, with and without
// update_history, in every regime of the springs (zero, sticking, slipping and reset, a normal
// component that the frame correction rotates away).
//
// Tolerance: 1e-12 relative to the size of each quantity (force: k_n delta + |F|; torque: that
// times the lever; springs: |xi| + F_crit / k). The fast law differs by a few ulp where it
// multiplies by a reciprocal instead of dividing (n, the spring resets) and forms the frame
// correction's ratio as one root; any error of the law itself is of order 1 in these units.
#define BOOST_TEST_MODULE contact_law
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "compare/contacts_compare.hpp"
#include "fast/contact_law.hpp"
#include "reference/contact_law.hpp"

using namespace jampack;
using Vec = Eigen::Vector3d;

namespace {

// The fast law for one contact: the reference's state in the fast layout, through the same
// feature dispatch the kernels use.
reference::ContactResponse fast_law(const InteractionParams& law, const reference::ContactState& c,
                                    reference::PairHistory& h, double dt, bool update) {
  const fast::LawConstants k = fast::law_constants(law, dt, update);
  fast::ContactKinematics kin{c.n(0), c.n(1), c.n(2), c.delta, c.R_eff, c.m_eff, c.lever_i, c.lever_j,
                              c.v(0), c.v(1), c.v(2), c.spin(0), c.spin(1), c.spin(2),
                              c.dw(0), c.dw(1), c.dw(2)};
  fast::ContactSprings s{h.xi(0), h.xi(1), h.xi(2), h.xi_roll(0), h.xi_roll(1), h.xi_roll(2), h.xi_twist};
  fast::ContactResponse f{};
  fast::dispatch_features(law, [&]<Tangential T, bool Rl, Twisting Tw>() {
    f = fast::contact_response<T, Rl, Tw>(k, kin, s);
  });
  if (law.tangential == Tangential::linear_history) h.xi = Vec(s.ex, s.ey, s.ez);
  if (law.rolling == Rolling::sds) h.xi_roll = Vec(s.rx, s.ry, s.rz);
  if (law.twisting != Twisting::none) h.xi_twist = s.twist;
  return {Vec(f.Fx, f.Fy, f.Fz), Vec(f.Tix, f.Tiy, f.Tiz), Vec(f.Tjx, f.Tjy, f.Tjz)};
}

Vec unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  const Vec v(g(rng), g(rng), g(rng));
  return v / v.norm();
}

// A spring of one of four kinds: zero; short, in the tangent plane (sticks); long (slips, reset);
// with a normal component (the frame correction rotates it into the plane).
Vec spring(std::mt19937_64& rng, const Vec& n, double stick_length, int kind) {
  const Vec t = unit(rng);
  const Vec in_plane = (t - t.dot(n) * n).normalized();
  switch (kind) {
    case 0: return Vec::Zero();
    case 1: return 0.3 * stick_length * in_plane;
    case 2: return 20 * stick_length * in_plane;
    default: return stick_length * (in_plane + 0.5 * n);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(fast_and_reference_laws_agree_on_the_same_contact_states) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(0, 1);
  const double dt = 0.03;
  int slipping = 0, sticking = 0, rotated = 0, worst_law = -1;
  double worst = 0;
  const auto laws = compare::standard_laws();
  for (std::size_t l = 0; l < laws.size(); ++l) {
    const InteractionParams& law = laws[l].law;
    for (int trial = 0; trial < 4000; ++trial) {
      const bool wall = trial % 2 == 1, update = trial % 4 < 2;
      const int kind = (trial / 4) % 4;
      const double Ri = 0.5 * (0.7 + 0.6 * u(rng)), Rj = 0.5 * (0.7 + 0.6 * u(rng));
      const double mi = 0.5 + u(rng), mj = 0.5 + u(rng);
      reference::ContactState c;
      c.n = wall ? Vec(0, 0, u(rng) < 0.5 ? 1.0 : -1.0) : unit(rng);
      c.delta = std::pow(10.0, -6 + 5 * u(rng)) * Ri;  // 1e-6 .. 0.1 of the radius
      c.R_eff = wall ? Ri : Ri * Rj / (Ri + Rj);
      c.m_eff = wall ? mi : mi * mj / (mi + mj);
      c.lever_i = wall ? Ri : Ri - 0.5 * c.delta;
      c.lever_j = wall ? 0.0 : Rj - 0.5 * c.delta;
      const double speed = std::pow(10.0, -4 + 3 * u(rng));
      const Vec wi = speed * unit(rng), wj = wall ? Vec::Zero() : Vec(speed * unit(rng));
      c.v = speed * unit(rng);
      c.spin = Ri * wi + (wall ? Vec::Zero() : Vec(Rj * wj));
      c.dw = wi - wj;
      // Spring lengths at which the cap is reached: mu F_n / k.
      const double F_n = law.kn * c.delta;
      reference::PairHistory h;
      if (law.kt > 0) h.xi = spring(rng, c.n, law.mu_s * F_n / law.kt, kind);
      if (law.k_roll > 0) h.xi_roll = spring(rng, c.n, law.mu_roll * F_n / law.k_roll, (kind + 1) % 4);
      h.xi_twist = (kind == 2 ? 20.0 : 0.3) * (u(rng) - 0.5) * 1e-2;
      reference::PairHistory h_fast = h;
      const reference::ContactResponse a = reference::contact_law(law, c, h, dt, update);
      const reference::ContactResponse b = fast_law(law, c, h_fast, dt, update);

      const double force_scale = law.kn * c.delta + a.F.norm();
      const double torque_scale = force_scale * (Ri + Rj);
      const double spring_scale = h.xi.norm() + h.xi_roll.norm() + std::abs(h.xi_twist) +
                                  (law.kt > 0 ? law.mu_s * force_scale / law.kt : 0) +
                                  (law.k_roll > 0 ? law.mu_roll * force_scale / law.k_roll : 0);
      const double e = std::max({(a.F - b.F).norm() / force_scale,
                                 (a.tau_i - b.tau_i).norm() / torque_scale,
                                 (a.tau_j - b.tau_j).norm() / torque_scale,
                                 ((h.xi - h_fast.xi).norm() + (h.xi_roll - h_fast.xi_roll).norm() +
                                  std::abs(h.xi_twist - h_fast.xi_twist)) / spring_scale});
      if (!(e <= worst)) {
        worst = e;
        worst_law = static_cast<int>(l);
      }
      BOOST_TEST_REQUIRE(e <= 1e-12, laws[l].name << ", trial " << trial << " (wall " << wall
                                                  << ", update " << update << ", spring kind " << kind
                                                  << "): relative difference " << e);
      // Which regime the sliding law was in (reference): slipping |F_t| = mu_s |F_n|.
      if (law.tangential == Tangential::linear_history && update) {
        const Vec F_t = a.F - a.F.dot(c.n) * c.n;
        const double F_ncrit = std::abs(a.F.dot(c.n));
        if (std::abs(F_t.norm() - law.mu_s * F_ncrit) <= 1e-12 * F_ncrit) ++slipping;
        else if (F_t.norm() < law.mu_s * F_ncrit) ++sticking;
        if (kind == 3) ++rotated;
      }
    }
  }
  BOOST_TEST_MESSAGE("largest relative difference " << worst << " ("
                                                    << (worst_law >= 0 ? laws[worst_law].name : "-") << ")");
  // Every regime was visited (otherwise the comparison proves less than it claims).
  BOOST_TEST(slipping > 500);
  BOOST_TEST(sticking > 500);
  BOOST_TEST(rotated > 500);
}

// Values the law must give, through both codes: a static overlap is Hooke's k_n delta along n;
// a sliding spring beyond the cap gives |F_t| = mu_s F_n and is reset to the capped length
// (Luding eq. 20: k_t xi = -F_t without velocity); a new contact (zero spring) slipping gives no
// capped force at all, as LAMMPS.
BOOST_AUTO_TEST_CASE(static_overlap_and_coulomb_cap_take_their_analytic_values) {
  const InteractionParams law = compare::standard_laws()[4].law;  // + sliding (linear_history)
  BOOST_REQUIRE(law.tangential == Tangential::linear_history);
  reference::ContactState c;
  c.n = Vec(0.6, 0.0, 0.8);
  c.delta = 1e-3;
  c.R_eff = 0.25;
  c.m_eff = 0.5;
  c.lever_i = c.lever_j = 0.5 - 0.5e-3;
  c.v = c.spin = c.dw = Vec::Zero();
  for (const bool fast : {false, true}) {
    const auto law_of = [&](reference::PairHistory& h, bool update) {
      return fast ? fast_law(law, c, h, 0.03, update) : reference::contact_law(law, c, h, 0.03, update);
    };
    reference::PairHistory h;
    const auto f = law_of(h, true);
    BOOST_TEST((f.F - law.kn * c.delta * c.n).norm() <= 1e-15 * law.kn * c.delta);  // rounding of n
    BOOST_TEST(f.tau_i.norm() == 0.0);
    // A tangential spring ten times the cap, in the tangent plane.
    const Vec t = Vec(0.8, 0.0, -0.6);
    const double cap = law.mu_s * law.kn * c.delta;
    h.xi = 10 * cap / law.kt * t;
    const auto g = law_of(h, true);
    const Vec F_t = g.F - g.F.dot(c.n) * c.n;
    BOOST_TEST(F_t.norm() == cap, boost::test_tools::tolerance(1e-14));
    BOOST_TEST((F_t / F_t.norm() + t).norm() < 1e-14);  // against the spring
    BOOST_TEST((law.kt * h.xi + F_t).norm() < 1e-14 * cap);
    BOOST_TEST(g.tau_i.norm() == c.lever_i * cap, boost::test_tools::tolerance(1e-13));
    // A zero spring slipping (relative tangential motion only, no update): no capped force.
    reference::PairHistory zero;
    c.v = Vec(0.8, 0, -0.6) * 1e3;
    const auto z = law_of(zero, false);
    BOOST_TEST((z.F - z.F.dot(c.n) * c.n).norm() <= 1e-15 * law.kn * c.delta);  // only the normal force
    c.v = Vec::Zero();
  }
}
