// Stiff and extreme cases of the contact law, on both kernels: the rough limit (mu = 1e6), where
// the undamped tangential spring reverses the contact-point slip exactly when its period equals
// the normal one (k_t = 2/7 k_n, dem-model.md §4.1c); and the stiffness k_n over six decades with
// dt scaled to the contact time, where the restitution coefficient of coeff_restitution damping
// must not move.
#define BOOST_TEST_MODULE contact_stability
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numbers>

#include "core/contact_params.hpp"
#include "fast/contacts.hpp"
#include "reference/contacts.hpp"
#include "sim/verlet.hpp"
#include "tests/verlet_step.hpp"

using namespace jampack;
namespace bdata = boost::unit_test::data;

namespace {

struct Outcome {
  double normal_after, slip_before, slip_after;  // relative velocities
  long steps_in_contact;
  bool finite;
};

// Two unit-mass spheres of radius 1/2 approaching along x at v_n with a relative tangential
// velocity v_t along y (no spin), integrated with the chosen kernel until they separate.
Outcome collide(const InteractionParams& law, double v_n, double v_t, double dt, bool fast_kernel) {
  const Box box = Box::from_lammps(0, 20, 0, 20, 0, 20);
  Particles p;
  p.resize(2);
  p.radius = {0.5, 0.5};
  p.position = {9.5, 10.0, 10.0, 10.5 + 0.25 * v_n * dt, 10.0, 10.0};
  p.velocity = {0.5 * v_n, 0.5 * v_t, 0, -0.5 * v_n, -0.5 * v_t, 0};
  p.omega.assign(6, 0.0);
  p.force.assign(6, 0.0);
  p.torque.assign(6, 0.0);
  const std::vector<double> mass{1.0, 1.0};
  reference::HistoryMap history;
  fast::ContactKernel kernel(law, 0.1, 1);
  ContactForces f;
  auto forces = [&](Particles& q) {
    if (fast_kernel)
      kernel.compute(box, q, mass, dt, true, f);
    else
      f = reference::contact_forces(box, q, mass, law, history, dt, true);
    q.force = f.force;
    q.torque = f.torque;
  };
  // Contact-point slip along y: v_t,rel - (R_i w_i + R_j w_j) x n with n = -x (from j to i).
  auto slip = [](const Particles& q) {
    const double vy = q.velocity[1] - q.velocity[4];
    const double wz = 0.5 * q.omega[2] + 0.5 * q.omega[5];
    return vy + wz;  // ((R w) x n)_y = -(R w_z)(n_x) with n_x = -1
  };
  Outcome o{0, slip(p), 0, 0, true};
  bool touched = false;
  for (long step = 0; step < 10000000; ++step) {
    sim::velocity_verlet_step(p, mass, dt, forces);
    if (f.n_contacts) {
      touched = true;
      ++o.steps_in_contact;
    } else if (touched) {
      break;
    }
  }
  for (double v : p.velocity) o.finite = o.finite && std::isfinite(v);
  o.normal_after = p.velocity[3] - p.velocity[0];
  o.slip_after = slip(p);
  return o;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(contact_stability)

BOOST_DATA_TEST_CASE(rough_limit_reverses_the_contact_point_slip, bdata::make({false, true}), fast) {
  InteractionParams law;
  law.kn = 1.0;
  law.damping = Damping::velocity;
  law.gamma_n = 0.0;  // elastic: normal restitution 1
  law.tangential = Tangential::linear_history;
  law.kt = 2.0 / 7.0;  // tangential slip frequency sqrt(7/2 k_t / m_eff) = normal frequency
  law.xgamma_t = 0.0;
  law.mu_s = 1e6;  // never slides
  const double v = 1e-3, dt = 1e-3;
  const Outcome o = collide(law, v, 0.5 * v, dt, fast);
  BOOST_TEST_INFO((fast ? "fast" : "reference"));
  BOOST_TEST(o.finite);
  BOOST_TEST(o.normal_after / v == 1.0, boost::test_tools::tolerance(1e-3));  // dt = t_c / 2200
  // Slip reversed: u_after = -u_before, up to O(delta / R) ~ 1e-3 (levers R - delta/2).
  BOOST_TEST(std::abs(o.slip_after + o.slip_before) < 5e-3 * std::abs(o.slip_before));
}

InteractionParams restitution_law(double kn) {
  InteractionParams law;
  law.kn = kn;
  law.damping = Damping::coeff_restitution;
  law.restitution = 0.6;
  law.tangential = Tangential::linear_history;
  law.kt = 2.0 / 7.0 * kn;
  law.xgamma_t = 0.5;
  law.mu_s = 0.3;
  return law;
}

double restitution_at(double kn, bool fast, long* steps = nullptr, double* contact_time = nullptr) {
  const InteractionParams law = restitution_law(kn);
  const double m_eff = 0.5;
  const LinearContact lc = linear_contact(kn, normal_gamma(law, m_eff), m_eff);
  const double dt = lc.contact_time / 100;
  BOOST_TEST(dt < stability_limit(law, 1.0, 0.5).dt_max);
  const double v = 1e-2 * std::sqrt(kn);  // the same overlap fraction at every stiffness
  const Outcome o = collide(law, v, 0.3 * v, dt, fast);
  BOOST_TEST(o.finite);
  if (steps) *steps = o.steps_in_contact;
  if (contact_time) *contact_time = lc.contact_time;
  return o.normal_after / v;
}

// k_n 1e-3 .. 1e3 with dt = t_c / 100 and the impact speed scaled as sqrt(k_n) (same overlap
// fraction): the dimensionless problem is the same, so e must be the same to rounding, and within
// the O(dt / t_c) integration error (measured 0.45 %) of the closed form.
BOOST_DATA_TEST_CASE(restitution_holds_over_six_decades_of_stiffness,
                     bdata::make({1e-3, 1e3}) * bdata::make({false, true}), kn, fast) {
  long steps = 0, steps_1 = 0;
  double t_c = 0, t_c1 = 0;
  const double e = restitution_at(kn, fast, &steps, &t_c);
  const double e_1 = restitution_at(1.0, fast, &steps_1, &t_c1);
  BOOST_TEST_INFO("kn = " << kn << (fast ? " fast" : " reference"));
  BOOST_TEST(e == e_1, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(steps == steps_1);
  BOOST_TEST(e == 0.6, boost::test_tools::tolerance(1e-2));
  BOOST_TEST(std::abs(steps * t_c / 100 - t_c) <= 2 * t_c / 100);
}

BOOST_AUTO_TEST_SUITE_END()
