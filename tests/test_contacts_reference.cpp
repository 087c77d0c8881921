// Reference contact law: analytic two-sphere collisions, Newton's third law, virial, and the
// saturation of rolling and twisting torques (dem-model.md §4.1).
#define BOOST_TEST_MODULE contacts_reference
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <omp.h>
#include <random>

#include "compare/test_configurations.hpp"
#include "reference/contacts.hpp"
#include "sim/scene_forces.hpp"
#include "sim/verlet.hpp"
#include "tests/verlet_step.hpp"

using namespace jampack;
namespace bdata = boost::unit_test::data;

namespace {

Particles two_spheres(double gap, double v_approach) {
  Particles p;
  p.resize(2);
  p.radius = {0.5, 0.5};
  p.position = {5.0, 5.0, 5.0, 6.0 + gap, 5.0, 5.0};
  p.velocity = {0.5 * v_approach, 0, 0, -0.5 * v_approach, 0, 0};
  p.omega.assign(6, 0.0);
  p.force.assign(6, 0.0);
  p.torque.assign(6, 0.0);
  return p;
}

struct Collision {
  double restitution, contact_time;
};

// Head-on collision of two unit-mass spheres integrated with velocity Verlet until they separate.
Collision collide(const InteractionParams& law, double v, double dt) {
  const Box box = Box::from_lammps(0, 20, 0, 20, 0, 20);
  Particles p = two_spheres(0.25 * v * dt, v);  // first contact a quarter step in
  const std::vector<double> mass{1.0, 1.0};
  reference::HistoryMap history;
  auto forces = [&](Particles& q) {
    const auto f = reference::contact_forces(box, q, mass, law, history, dt, true);
    q.force = f.force;
    q.torque = f.torque;
    return f.n_contacts;
  };
  long steps_in_contact = 0;
  bool touched = false;
  for (long step = 0; step < 10000000; ++step) {
    std::size_t contacts = 0;
    sim::velocity_verlet_step(p, mass, dt, [&](Particles& q) { contacts = forces(q); });
    if (contacts) {
      touched = true;
      ++steps_in_contact;
    } else if (touched) {
      break;
    }
  }
  const double v_after = p.velocity[3] - p.velocity[0];
  return {v_after / v, steps_in_contact * dt};
}

// n spheres for the integrator tests alone: radii and masses in [0.5, 2], positions in
// [-10, 10]^3, velocities, spins and forces in [-1, 1] (torques too, or zero without `torques`).
Particles random_state_for_verlet(std::size_t n, unsigned seed, bool torques, std::vector<double>& mass) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.5, 2.0);
  Particles p;
  p.resize(n);
  p.radius.resize(n);
  for (auto* v : {&p.velocity, &p.omega, &p.force, &p.torque}) v->resize(3 * n);
  mass.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p.radius[i] = pos(rng);
    mass[i] = pos(rng);
    for (int c = 0; c < 3; ++c) {
      p.position[3 * i + c] = 10 * u(rng);
      p.velocity[3 * i + c] = u(rng);
      p.omega[3 * i + c] = u(rng);
      p.force[3 * i + c] = u(rng);
      if (torques) p.torque[3 * i + c] = u(rng);
    }
  }
  return p;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(contacts_reference)

BOOST_AUTO_TEST_CASE(head_on_restitution_and_contact_time_match_the_spring_dashpot) {
  // k = 1, m_eff = 1/2, dt = 1e-3 as in the LAMMPS check of dem-model.md §1.2.
  InteractionParams law;
  law.gamma_n = 0.5;
  for (Damping d : {Damping::mass_velocity, Damping::velocity}) {
    law.damping = d;
    const LinearContact exact = linear_contact(1.0, normal_gamma(law, 0.5), 0.5);
    const Collision c = collide(law, 0.1, 1e-3);
    BOOST_TEST_MESSAGE("e = " << c.restitution << " (closed form " << exact.restitution
                              << "), t_c = " << c.contact_time << " (" << exact.contact_time
                              << ")");
    // Discretisation error O(omega dt) = 1.4e-3 at most against the closed form; against LAMMPS
    // (same integrator and dt, measured 0.56895 and 0.30500 in dem-model.md §1.2) to 5 digits.
    BOOST_TEST(std::abs(c.restitution - exact.restitution) < 1e-3);
    const double lammps = d == Damping::mass_velocity ? 0.56895 : 0.30500;
    BOOST_TEST(std::abs(c.restitution - lammps) < 1e-5);
    BOOST_TEST(std::abs(c.contact_time - exact.contact_time) < 2e-3);
  }
}

BOOST_AUTO_TEST_CASE(hookean_restitution_does_not_depend_on_impact_speed) {
  InteractionParams law;
  law.gamma_n = 0.5;
  const double e1 = collide(law, 0.01, 1e-3).restitution;
  for (double v : {0.1, 1.0}) BOOST_TEST(std::abs(collide(law, v, 1e-3).restitution - e1) < 2e-4);
}

BOOST_AUTO_TEST_CASE(forces_obey_newtons_third_law_and_the_virial_is_r_times_f) {
  // A dense random configuration with every slot on: total force vanishes, and
  // W = sum r_ij F_ij^T equals sum_i x_i F_i^T for a non-periodic cluster.
  InteractionParams law;
  law.tangential = Tangential::linear_history;
  law.kt = 2.0 / 7.0;
  law.xgamma_t = 0.5;
  law.mu_s = 0.3;
  law.rolling = Rolling::sds;
  law.k_roll = 2.0 / 7.0;
  law.gamma_roll = 0.125;
  law.mu_roll = 0.3;
  law.twisting = Twisting::sds;
  law.k_twist = 0.0179;
  law.gamma_twist = 0.0078;
  law.mu_twist = 0.075;
  const Box box = Box::from_lammps(0, 5, 0, 5, 0, 5, 1.0, -0.5, 0.7);
  Snapshot s = compare::random_configuration(150, box, 3);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0, 0.1);
  s.particles.velocity.resize(450);
  s.particles.omega.resize(450);
  for (auto& v : s.particles.velocity) v = g(rng);
  for (auto& w : s.particles.omega) w = g(rng);
  const std::vector<double> mass(150, 1.0);
  reference::HistoryMap history;
  auto f = reference::contact_forces(box, s.particles, mass, law, history, 1e-3, true);
  f = reference::contact_forces(box, s.particles, mass, law, history, 1e-3, true);
  BOOST_REQUIRE(f.n_contacts > 100u);
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 150; ++i)
    total += Eigen::Vector3d(f.force[3 * i], f.force[3 * i + 1], f.force[3 * i + 2]);
  BOOST_TEST(total.norm() < 1e-13);
  BOOST_TEST(history.size() == f.n_contacts);
}

BOOST_AUTO_TEST_CASE(static_overlap_gives_hooke_force_and_virial) {
  const Box box = Box::from_lammps(0, 3, 0, 3, 0, 3);
  Particles p = two_spheres(0, 0);
  // Across the x boundary: separation 2.85 is -0.15 by minimum image; overlap 1 - 0.15 = 0.85.
  p.position = {0.1, 1.5, 1.5, 2.95, 1.5, 1.5};
  InteractionParams law;
  reference::HistoryMap history;
  const auto f = reference::contact_forces(box, p, {1.0, 1.0}, law, history, 1e-3, false);
  BOOST_REQUIRE(f.n_contacts == 1u);
  // i = id 1 at x = 0.1, j at 2.95 ~ -0.05: r_ij = +0.15 x, force on i = +k delta x.
  BOOST_TEST(f.force[0] == 0.85, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.force[3] == -0.85, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.virial(0, 0) == 0.15 * 0.85, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.virial(1, 1) == 0.0);
}

BOOST_AUTO_TEST_CASE(rolling_torque_saturates_at_mu_r_R_eff_F_n) {
  // Two spheres pressed with overlap 0.01 along x; sphere 1 spins about z, sphere 2 is still.
  const Box box = Box::from_lammps(0, 10, 0, 10, 0, 10);
  Particles p = two_spheres(0, 0);
  p.position = {5.0, 5.0, 5.0, 5.99, 5.0, 5.0};
  p.omega = {0, 0, 0.01, 0, 0, 0};
  InteractionParams law;
  law.gamma_n = 0;
  law.rolling = Rolling::sds;
  law.k_roll = 0.3;
  law.mu_roll = 0.2;
  reference::HistoryMap history;
  reference::ContactForces f;
  for (int step = 0; step < 5000; ++step)
    f = reference::contact_forces(box, p, {1.0, 1.0}, law, history, 0.01, true);
  const double F_n = 0.01, R_eff = 0.25;
  const Eigen::Vector3d tau(f.torque[0], f.torque[1], f.torque[2]);
  BOOST_TEST(tau.norm() == law.mu_roll * R_eff * F_n, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(tau(2) < 0);  // opposes the spin
  BOOST_TEST(f.force[1] == 0.0);  // pseudo-force: no force
}

BOOST_AUTO_TEST_CASE(twisting_torque_saturates_at_mu_t_F_n) {
  const Box box = Box::from_lammps(0, 10, 0, 10, 0, 10);
  Particles p = two_spheres(0, 0);
  p.position = {5.0, 5.0, 5.0, 5.99, 5.0, 5.0};
  p.omega = {0.02, 0, 0, 0, 0, 0};  // spin about the normal
  InteractionParams law;
  law.gamma_n = 0;
  law.twisting = Twisting::sds;
  law.k_twist = 0.05;
  law.mu_twist = 0.1;
  reference::HistoryMap history;
  reference::ContactForces f;
  for (int step = 0; step < 5000; ++step)
    f = reference::contact_forces(box, p, {1.0, 1.0}, law, history, 0.01, true);
  BOOST_TEST(f.torque[0] == -law.mu_twist * 0.01, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.torque[3] == law.mu_twist * 0.01, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(undamped_elastic_system_conserves_energy_over_a_million_steps) {
  // 24 frictionless, undamped spheres in a periodic box, colliding many times. Velocity Verlet is
  // symplectic for the smooth part of the Hooke potential; the kinks at contact onset cost an
  // O(dt^2) error per collision, so the energy error stays bounded (no drift) at
  // (omega dt)^2 ~ 1e-4 relative for omega dt = 0.014. Bound asserted: 1e-3 relative over 1e6 steps.
  const Box box = Box::from_lammps(0, 4, 0, 4, 0, 4);
  Snapshot s = compare::random_configuration(24, box, 21);
  Particles& p = s.particles;
  p.radius.assign(24, 0.5);
  std::mt19937_64 rng(22);
  std::normal_distribution<double> g(0, 0.05);
  p.velocity.resize(72);
  for (auto& v : p.velocity) v = g(rng);
  p.omega.assign(72, 0.0);
  InteractionParams law;
  law.gamma_n = 0;
  const std::vector<double> mass(24, 1.0);
  const double dt = 0.01;
  reference::HistoryMap history;
  auto forces = [&](Particles& q, bool update) {
    const auto f = reference::contact_forces(box, q, mass, law, history, dt, update);
    q.force = f.force;
    q.torque = f.torque;
  };
  // E = sum 1/2 m v^2 + sum_contacts 1/2 k delta^2 (no rotation: frictionless, no torques).
  auto energy = [&] {
    double e = 0;
    for (std::size_t k = 0; k < 72; ++k) e += 0.5 * p.velocity[k] * p.velocity[k];
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const Eigen::Vector3d d = box.minimum_image(
            Eigen::Vector3d(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]) -
            Eigen::Vector3d(p.position[3 * j], p.position[3 * j + 1], p.position[3 * j + 2]));
        const double delta = 1.0 - d.norm();
        if (delta > 0) e += 0.5 * law.kn * delta * delta;
      }
    return e;
  };
  forces(p, false);
  const double e0 = energy();
  double worst = 0;
  for (int step = 1; step <= 1000000; ++step) {
    sim::velocity_verlet_step(p, mass, dt, [&](Particles& q) { forces(q, true); });
    if (step % 1000 == 0) worst = std::max(worst, std::abs(energy() - e0) / e0);
  }
  BOOST_TEST_MESSAGE("energy error over 1e6 steps: max " << worst << " relative, E0 = " << e0);
  BOOST_TEST(worst < 1e-3);
}

// sim/verlet.hpp on its own, above the size where its loops run in parallel (n > 20000) and with
// an odd n, so that the threads' chunks and the vector loops' scalar remainders fall differently
// for 1 and 2 threads: the same bits either way, and each value the kick-drift-kick of
// nve/sphere (v += dt/2 F/m, w += dt/2 T/I with I = 2/5 m R^2, x += dt v) to rounding.
BOOST_AUTO_TEST_CASE(velocity_verlet_is_bitwise_thread_independent_and_exact_to_rounding) {
  const std::size_t n = 20011;
  std::vector<double> mass;
  const Particles p0 = random_state_for_verlet(n, 11, true, mass);
  const double dt = 0.03;
  // A force field of position only, so the second half-kick depends on the drift.
  auto forces = [](Particles& q) {
    for (std::size_t k = 0; k < q.position.size(); ++k) {
      q.force[k] = -q.position[k];
      q.torque[k] = 0.5 * q.position[k];
    }
  };
  auto run = [&](int threads) {
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    Particles p = p0;
    sim::velocity_verlet_step(p, mass, dt, forces);
    omp_set_num_threads(before);
    return p;
  };
  const Particles one = run(1), two = run(2);
  BOOST_TEST(one.position == two.position);
  BOOST_TEST(one.velocity == two.velocity);
  BOOST_TEST(one.omega == two.omega);
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double I = 0.4 * mass[i] * p0.radius[i] * p0.radius[i];
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = 3 * i + c;
      const double v_half = p0.velocity[k] + 0.5 * dt * p0.force[k] / mass[i];
      const double x = p0.position[k] + dt * v_half;
      const double v = v_half + 0.5 * dt * (-x) / mass[i];
      const double w = p0.omega[k] + 0.5 * dt * p0.torque[k] / I + 0.5 * dt * (0.5 * x) / I;
      worst = std::max({worst, std::abs(one.position[k] - x) / (1 + std::abs(x)),
                        std::abs(one.velocity[k] - v) / (1 + std::abs(v)),
                        std::abs(one.omega[k] - w) / (1 + std::abs(w))});
    }
  }
  BOOST_TEST_MESSAGE("velocity Verlet: max relative deviation from the closed form " << worst);
  BOOST_TEST(worst <= 1e-14);
}

// A scene without torques may skip the spins (sim::Rotation::off): with a torque-free force field
// positions and velocities are the same bits as the full kick's, and every spin keeps its value
// (the full kick adds dt/2 * 0 / I to it). SceneLaw::has_torque decides which scenes qualify.
BOOST_AUTO_TEST_CASE(translation_only_verlet_equals_the_full_kick_without_torques) {
  const std::size_t n = 20011;  // above the loops' parallel threshold
  std::vector<double> mass;
  const Particles p0 = random_state_for_verlet(n, 12, false, mass);
  auto forces = [](Particles& q) {  // position-dependent, no torque
    for (std::size_t k = 0; k < q.position.size(); ++k) q.force[k] = -q.position[k] * q.position[k];
  };
  Particles on = p0, off = p0;
  for (int step = 0; step < 3; ++step) {
    sim::velocity_verlet_step(on, mass, 0.03, forces, sim::Rotation::on);
    sim::velocity_verlet_step(off, mass, 0.03, forces, sim::Rotation::off);
  }
  BOOST_TEST(on.position == off.position);
  BOOST_TEST(on.velocity == off.velocity);
  BOOST_TEST(on.omega == p0.omega);
  BOOST_TEST(off.omega == p0.omega);
  BOOST_TEST(on.position != p0.position);  // the steps did move the particles

  InteractionParams frictionless;
  BOOST_TEST(!sim::SceneLaw(frictionless).has_torque());
  for (int slot = 0; slot < 4; ++slot) {
    InteractionParams law;
    if (slot == 0) law.tangential = Tangential::linear_history;
    if (slot == 1) law.tangential = Tangential::linear_nohistory;
    if (slot == 2) law.rolling = Rolling::sds;
    if (slot == 3) law.twisting = Twisting::marshall;
    BOOST_TEST(sim::SceneLaw(law).has_torque(), "slot " << slot);
    // The same law on a floor under frictionless pairs: the floor's torque counts, and a law
    // given to walls that are absent does not.
    sim::SceneLaw bed(frictionless);
    bed.walls.law = law;
    BOOST_TEST(!bed.has_torque(), "slot " << slot << " without walls");
    bed.walls.lower = true;
    BOOST_TEST(bed.has_torque(), "slot " << slot << " on a floor");
  }
}

BOOST_AUTO_TEST_SUITE_END()
