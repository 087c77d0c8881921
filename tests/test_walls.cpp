// Flat walls and gravity against closed forms, on both kernel families (sim::SceneForces):
//  - a sphere bouncing on a floor: restitution and contact time of the linear spring-dashpot with
//    m_eff = m (dem-model.md §4.1a), independent of the impact speed;
//  - oblique impacts in the gross-sliding regime |u_0| > 7/2 mu (1 + e) v_n, u_0 the contact-point
//    slip: the centre's tangential velocity changes by mu (1 + e) v_n against the slip and the spin
//    by 5/2 mu (1 + e) v_n / R (rigid-body theory, §4.1c; the LAMMPS run of §3.6 gives
//    v_x 4.79998, w_y 1.00009, v_z 1.0002 for v = (5, 0, -1), mu = 0.1, e = 1);
//  - the rough limit (mu = 1e6, k_t = 2/7 k_n, so the wall's tangential period equals the normal
//    one: 7 k_t / (2 m) = k_n / m): the slip reverses, u_after = -u_before;
//  - a floor and a ceiling mirror each other; rolling and twisting torques against a wall saturate
//    at mu_r R F_n and mu_t F_n;
//  - a bed settled on a floor under gravity: the walls carry its weight, sum F_wall = -M g.
#define BOOST_TEST_MODULE walls
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numbers>

#include "compare/contacts_compare.hpp"
#include "core/contact_params.hpp"
#include "sim/scene_forces.hpp"
#include "sim/verlet.hpp"
#include "tests/verlet_step.hpp"

using namespace jampack;
namespace bdata = boost::unit_test::data;

namespace {

const char* kernels[] = {"reference", "fast"};

// One sphere of unit mass and radius 1/2 in a periodic 10 x 10 box, a floor at z = 0.
struct Impact {
  Eigen::Vector3d v, w;       // after leaving the wall
  Eigen::Vector3d v0, w0;     // before
  long steps_in_contact = 0;
};

sim::SceneLaw floor_law(const InteractionParams& law) {
  sim::SceneLaw s;
  s.pair = law;
  s.walls.lower = true;
  s.walls.z_lower = 0;
  s.walls.law = law;
  return s;
}

Impact impact(const std::string& kernel, const InteractionParams& law, const Eigen::Vector3d& v0,
              const Eigen::Vector3d& w0, double dt) {
  const Box box = Box::from_lammps(0, 10, 0, 10, -5, 5);
  Particles p;
  p.resize(1);
  p.radius = {0.5};
  p.position = {5, 5, 0.5 - 0.25 * v0(2) * dt};  // touching within a step
  p.velocity = {v0(0), v0(1), v0(2)};
  p.omega = {w0(0), w0(1), w0(2)};
  p.force.assign(3, 0.0);
  p.torque.assign(3, 0.0);
  const std::vector<double> mass{1.0};
  auto engine = sim::make_scene_forces(kernel, floor_law(law), 0.1, 1);
  ContactForces f;
  bool update = false;
  auto forces = [&](Particles& q) {
    engine->compute(box, q, mass, dt, update, f);
    q.force = f.force;
    q.torque = f.torque;
  };
  forces(p);
  update = true;
  Impact out;
  out.v0 = v0;
  out.w0 = w0;
  bool touched = false;
  for (long step = 0; step < 1000000; ++step) {
    sim::velocity_verlet_step(p, mass, dt, forces);
    if (f.n_wall_contacts > 0) {
      touched = true;
      ++out.steps_in_contact;
    } else if (touched) {
      break;
    }
  }
  out.v = Eigen::Vector3d(p.velocity[0], p.velocity[1], p.velocity[2]);
  out.w = Eigen::Vector3d(p.omega[0], p.omega[1], p.omega[2]);
  return out;
}

InteractionParams frictional(double kn, double mu) {
  InteractionParams law;
  law.kn = kn;
  law.damping = Damping::velocity;
  law.gamma_n = 0;  // e = 1
  law.tangential = Tangential::linear_history;
  law.kt = 2.0 / 7.0 * kn;
  law.xgamma_t = 0;
  law.mu_s = mu;
  return law;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(walls)

BOOST_DATA_TEST_CASE(normal_bounce_has_the_closed_form_restitution_and_contact_time,
                     bdata::xrange(2), k) {
  // mass_velocity damping with m_eff = m: gamma = gamma_n m, e = exp(-zeta pi / sqrt(1 - zeta^2)).
  InteractionParams law;
  law.kn = 1e4;
  law.gamma_n = 20;  // zeta = gamma_n m / (2 sqrt(k m)) = 0.1
  const LinearContact lc = linear_contact(law.kn, law.gamma_n * 1.0, 1.0);
  const double dt = lc.contact_time / 400;
  for (double speed : {0.01, 1.0}) {
    const Impact o = impact(kernels[k], law, {0, 0, -speed}, {0, 0, 0}, dt);
    const double e = o.v(2) / speed;
    BOOST_TEST_INFO(kernels[k] << " speed " << speed << ": e = " << e << " (closed form "
                    << lc.restitution << "), steps in contact " << o.steps_in_contact);
    BOOST_TEST(std::abs(e - lc.restitution) < 2e-3);
    BOOST_TEST(std::abs(o.steps_in_contact * dt - lc.contact_time) <= 2 * dt);
    BOOST_TEST(o.v(0) == 0.0);
    BOOST_TEST(o.w.norm() == 0.0);
  }
}

BOOST_DATA_TEST_CASE(oblique_impact_in_gross_sliding_matches_rigid_body_theory, bdata::xrange(2), k) {
  const double mu = 0.1, R = 0.5;
  struct Case {
    Eigen::Vector3d v0, w0;
    bool damped;
  };
  // Incident slips from 1.4x to 30x the sliding threshold 7/2 mu (1 + e) v_n, a spinning sphere
  // dropped vertically (Chung & Ooi test 6), and a damped (e < 1) impact with limit_damping, so
  // that the normal impulse is m (1 + e) v_n with e as measured. (With damping the normal force
  // jumps to eta v_n at first touch while the spring starts from zero: the friction is below its
  // cap for t = mu eta v_n / (k_t u_0), a 0.6 % impulse deficit at u_0 = 3; hence u_0 = 40.)
  const Case cases[] = {{{5, 0, -1}, {0, 0, 0}, false},  {{1, 0, -1}, {0, 0, 0}, false},
                        {{2, 1, -1}, {0, 0, 0}, false},  {{0, 0, -1}, {0, -20, 0}, false},
                        {{0.3, -3, -0.5}, {1, 0, 2}, false}, {{40, 0, -1}, {0, 0, 0}, true}};
  for (const Case& c : cases) {
    InteractionParams law = frictional(1e4, mu);
    if (c.damped) {
      law.damping = Damping::coeff_restitution;
      law.restitution = 0.5;
      law.limit_damping = true;
    }
    const double dt = std::numbers::pi * std::sqrt(1.0 / law.kn) / 200;
    const Impact o = impact(kernels[k], law, c.v0, c.w0, dt);
    const double v_n = -c.v0(2), e = o.v(2) / v_n;
    // Slip of the contact point (at -R z): u = v_t - R w x n with n = +z.
    const Eigen::Vector3d n(0, 0, 1);
    const Eigen::Vector3d u0 = Eigen::Vector3d(c.v0(0), c.v0(1), 0) - R * c.w0.cross(n);
    BOOST_REQUIRE(u0.norm() > 1.3 * 3.5 * mu * (1 + e) * v_n);  // gross sliding throughout
    const Eigen::Vector3d slip_dir = u0 / u0.norm();
    const double J = mu * (1 + e) * v_n;  // tangential impulse per unit mass
    const Eigen::Vector3d v_expected = Eigen::Vector3d(c.v0(0), c.v0(1), 0) - J * slip_dir;
    // The friction impulse -J m slip_dir acts at the contact point -R n: its moment
    // (-R n) x (-J m slip_dir) = R J m n x slip_dir, over I = 2/5 m R^2.
    const Eigen::Vector3d w_expected = c.w0 + 2.5 * J / R * n.cross(slip_dir);
    BOOST_TEST_INFO(kernels[k] << " v0 " << c.v0.transpose() << " w0 " << c.w0.transpose()
                               << ": v " << o.v.transpose() << " (theory " << v_expected.transpose()
                               << "), w " << o.w.transpose() << " (theory " << w_expected.transpose()
                               << "), e " << e);
    BOOST_TEST((Eigen::Vector3d(o.v(0), o.v(1), 0) - v_expected).norm() < 1e-3 * J);
    BOOST_TEST((o.w - w_expected).norm() < 1e-3 * 2.5 * J / R);
    if (!c.damped) BOOST_TEST(std::abs(e - 1) < 1e-3);
  }
  // The LAMMPS run of dem-model.md §3.6 (its dt unknown): v_x 4.79998, w_y 1.00009, v_z 1.0002.
  const Impact o = impact(kernels[k], frictional(1e4, mu), {5, 0, -1}, {0, 0, 0}, 1e-4);
  BOOST_TEST(std::abs(o.v(0) - 4.79998) < 1e-4);
  BOOST_TEST(std::abs(o.w(1) - 1.00009) < 3e-4);
  BOOST_TEST(std::abs(o.v(2) - 1.0002) < 5e-4);
}

BOOST_DATA_TEST_CASE(rough_wall_reverses_the_contact_point_slip, bdata::xrange(2), k) {
  // mu = 1e6: no sliding. The wall's tangential mode (omega_t^2 = 7 k_t / (2 m)) has the normal
  // one's period at k_t = 2/7 k_n, so the contact ends after half a tangential period and the
  // slip u = v_x - R w_y is reversed; the centre keeps 3/7 of v_x when it starts without spin.
  const InteractionParams law = frictional(1e4, 1e6);
  const double dt = std::numbers::pi * std::sqrt(1.0 / law.kn) / 400;
  const Impact o = impact(kernels[k], law, {0.8, 0, -1}, {0, 0, 0}, dt);
  const double u0 = 0.8, u1 = o.v(0) - 0.5 * o.w(1);
  BOOST_TEST_INFO(kernels[k] << ": slip before " << u0 << ", after " << u1 << ", v_x " << o.v(0));
  BOOST_TEST(std::abs(u1 + u0) < 5e-3 * u0);
  BOOST_TEST(std::abs(o.v(0) - 3.0 / 7.0 * u0) < 5e-3 * u0);
}

BOOST_DATA_TEST_CASE(floor_and_ceiling_mirror_each_other, bdata::xrange(2), k) {
  // A sphere 0.3 above a floor and its mirror image 0.3 below a ceiling (z -> -z): F_z and the
  // in-plane torque components change sign, F_x, F_y and tau_z do not.
  InteractionParams law = frictional(1.0, 0.3);
  law.damping = Damping::mass_velocity;
  law.gamma_n = 0.5;
  law.xgamma_t = 0.5;
  law.rolling = Rolling::sds;
  law.k_roll = 0.2;
  law.gamma_roll = 0.1;
  law.mu_roll = 0.3;
  law.twisting = Twisting::sds;
  law.k_twist = 0.02;
  law.gamma_twist = 0.01;
  law.mu_twist = 0.1;
  const Box box = Box::from_lammps(0, 10, 0, 10, 0, 10);
  sim::SceneLaw scene(law);
  scene.walls.lower = scene.walls.upper = true;
  scene.walls.z_lower = 0;
  scene.walls.z_upper = 10;
  scene.walls.law = law;
  Particles p;
  p.resize(2);
  p.radius = {0.5, 0.5};
  p.position = {2, 2, 0.3, 7, 7, 9.7};
  p.velocity = {0.1, -0.2, 0.05, 0.1, -0.2, -0.05};
  p.omega = {0.3, 0.2, -0.4, -0.3, -0.2, -0.4};  // axial vector: (wx, wy, wz) -> (-wx, -wy, wz)
  const std::vector<double> mass{1.0, 1.0};
  auto engine = sim::make_scene_forces(kernels[k], scene, 0.1, 1);
  ContactForces f;
  for (int step = 0; step < 3; ++step) engine->compute(box, p, mass, 0.01, step > 0, f);
  BOOST_TEST(f.n_wall_contacts == 2u);
  BOOST_TEST(f.n_contacts == 0u);
  BOOST_TEST(f.force[2] > 0);
  const double s[3] = {1, 1, -1}, t[3] = {-1, -1, 1};
  for (int c = 0; c < 3; ++c) {
    BOOST_TEST(f.force[3 + c] == s[c] * f.force[c], boost::test_tools::tolerance(1e-14));
    BOOST_TEST(f.torque[3 + c] == t[c] * f.torque[c], boost::test_tools::tolerance(1e-14));
  }
}

BOOST_DATA_TEST_CASE(rolling_and_twisting_torques_against_a_wall_saturate, bdata::xrange(2), k) {
  // A sphere pressed into the floor at rest (overlap 0.01, F_n = k_n delta) spun steadily about x
  // (rolling) or z (twisting): the torques grow with the springs and cap at mu_r R F_n and
  // mu_t F_n.
  InteractionParams law;
  law.kn = 1.0;
  law.damping = Damping::velocity;
  law.gamma_n = 0;
  law.tangential = Tangential::linear_nohistory;
  law.mu_s = 0;  // no sliding force
  law.rolling = Rolling::sds;
  law.k_roll = 0.5;
  law.mu_roll = 0.2;
  law.twisting = Twisting::sds;
  law.k_twist = 0.05;
  law.mu_twist = 0.1;
  const Box box = Box::from_lammps(0, 10, 0, 10, 0, 10);
  Particles p;
  p.resize(1);
  p.radius = {0.5};
  p.position = {5, 5, 0.49};
  p.velocity.assign(3, 0.0);
  p.omega = {0.2, 0, 0.3};
  const std::vector<double> mass{1.0};
  auto engine = sim::make_scene_forces(kernels[k], floor_law(law), 0.1, 1);
  ContactForces f;
  for (int step = 0; step < 2000; ++step) engine->compute(box, p, mass, 0.01, step > 0, f);
  const double F_n = 0.01;
  // Rolling: torque along -x (opposing w_x) of R F_r with |F_r| = mu_r F_n.
  BOOST_TEST(f.torque[0] == -0.5 * 0.2 * F_n, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.torque[2] == -0.1 * F_n, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.force[2] == F_n, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(a_bed_at_rest_on_a_floor_weighs_on_it) {
  // 180 frictional spheres dropped onto a floor under gravity, damped to rest: Newton's third law
  // cancels the pair forces, so the floor carries the weight, sum F_wall = -M g, to within the
  // residual accelerations.
  compare::DenseConfigSpec spec = compare::wall_config();
  spec.n = 180;
  spec.phi = 0.3;
  spec.speed = 0;
  Snapshot s = compare::dense_random_spheres(spec);
  const std::vector<double> mass = sphere_masses(s.particles, spec.density);
  InteractionParams law;
  law.kn = 1.0;
  law.gamma_n = 0.5;
  law.tangential = Tangential::linear_history;
  law.kt = 2.0 / 7.0;
  law.xgamma_t = 0.5;
  law.mu_s = 0.3;
  sim::SceneLaw scene(law);
  scene.walls.lower = true;
  scene.walls.z_lower = s.box.zlo();
  scene.walls.law = law;
  scene.gravity = Eigen::Vector3d(0, 0, -2e-3);
  auto engine = sim::make_scene_forces("fast", scene, 0.1, 2);
  Particles& p = s.particles;
  ContactForces f;
  const double dt = 0.05;
  bool update = false;
  auto forces = [&](Particles& q) {
    engine->compute(s.box, q, mass, dt, update, f);
    q.force = f.force;
    q.torque = f.torque;
  };
  forces(p);
  update = true;
  double M = 0;
  for (double m : mass) M += m;
  double v_max = 0;
  long step = 0;
  for (; step < 60000; ++step) {
    sim::velocity_verlet_step(p, mass, dt, forces);
    if (step % 500 == 499) {
      v_max = 0;
      for (double v : p.velocity) v_max = std::max(v_max, std::abs(v));
      if (v_max < 1e-7) break;
    }
  }
  BOOST_TEST_MESSAGE("bed at rest after " << step << " steps: max |v| " << v_max << ", wall force "
                     << f.wall_force.transpose() << ", weight " << M * 2e-3 << ", wall contacts "
                     << f.n_wall_contacts);
  BOOST_TEST(v_max < 1e-7);
  BOOST_TEST(f.n_wall_contacts > 20u);
  BOOST_TEST(f.wall_force(2) == M * 2e-3, boost::test_tools::tolerance(1e-4));
  BOOST_TEST(std::abs(f.wall_force(0)) < 1e-6 * M * 2e-3 * 1e3);
  // Nobody fell through the floor or sank into it beyond a small overlap.
  for (std::size_t i = 0; i < p.size(); ++i) BOOST_TEST(p.position[3 * i + 2] > s.box.zlo() + 0.4 * p.radius[i]);
}

BOOST_AUTO_TEST_SUITE_END()
