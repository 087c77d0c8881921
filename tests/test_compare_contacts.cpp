// The contact-kernel gate (compare/contacts_compare.hpp): fast/contacts against
// reference/contacts on dense random overlapping spheres, every feature set; trajectories with
// history across list rebuilds and re-ordering; bitwise determinism for 1 and 2 threads.
#define BOOST_TEST_MODULE compare_contacts
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <string>

#include "core/parallel_for.hpp"
#include "compare/contacts_compare.hpp"
#include "core/errors.hpp"
#include "fast/contacts.hpp"
#include "sim/scene_forces.hpp"
#include "sim/verlet.hpp"
#include "tests/verlet_step.hpp"
#include <tuple>

using namespace jampack;
namespace bdata = boost::unit_test::data;

BOOST_AUTO_TEST_SUITE(compare_contacts)

// compare::gate_config(0|1): phi 0.55 with the largest legal tilts and 30 % polydispersity;
// phi 0.70 monodisperse, tilted the other way; both with a third of the particles outside the cell.
BOOST_DATA_TEST_CASE(one_evaluation_agrees_for_every_feature_set,
                     bdata::xrange(static_cast<int>(compare::standard_laws().size())) * bdata::xrange(2),
                     law_index, config) {
  const auto named = compare::standard_laws()[law_index];
  const Snapshot s = compare::dense_random_spheres(compare::gate_config(config));
  const auto mass = sphere_masses(s.particles, 1.0);
  const auto c = compare::compare_contact_forces(s, mass, named.law, 2);
  BOOST_TEST_INFO(named.name << ", configuration " << config);
  BOOST_TEST(c.contacts_reference > 3 * s.particles.size() / 2);  // dense: > 3 contacts per sphere
  BOOST_TEST(c.same_contact_set);
  BOOST_TEST(c.force_error <= 1e-12);
  BOOST_TEST(c.torque_error <= 1e-12);
  BOOST_TEST(c.virial_error <= 1e-12);
  BOOST_TEST(c.particle_virial_error <= 1e-12);
  BOOST_TEST(c.particle_virial_sum_error <= 1e-12);
}

// `steps` velocity-Verlet steps of the fast kernel from p (after LAMMPS's setup, forces of the
// state with the springs not advanced, if `setup`); returns the forces of the last step.
ContactForces run_fast(fast::ContactKernel& kernel, const Box& box, Particles& p,
                       const std::vector<double>& mass, double dt, long steps, bool setup = true) {
  ContactForces f;
  auto forces = [&](Particles& q, bool update) {
    kernel.compute(box, q, mass, dt, update, f);
    q.force = f.force;
    q.torque = f.torque;
  };
  if (setup) forces(p, false);
  for (long k = 0; k < steps; ++k)
    sim::velocity_verlet_step(p, mass, dt, [&](Particles& q) { forces(q, true); });
  return f;
}

InteractionParams law_named(const std::string& name) {
  for (const auto& n : compare::standard_laws())
    if (n.name == name) return n.law;
  throw std::runtime_error("no law " + name);
}

// compare::relaxation_spec(): over-compressed spheres at rest relaxing under damping, a
// dissipative flow where rounding differences do not grow (compare/contacts_compare.hpp).
BOOST_DATA_TEST_CASE(ten_thousand_steps_with_history_agree, bdata::xrange(2), k) {
  const char* names[] = {"+ sliding (linear_history)", "all (mu_s = mu_r = mu_t = 0.3)"};
  const Snapshot s = compare::dense_random_spheres(compare::relaxation_spec());
  const auto mass = sphere_masses(s.particles, 1.0);
  const auto t = compare::compare_trajectories(s, mass, law_named(names[k]), 0.02, 10000, 0.1, 2, 0);
  BOOST_TEST_INFO(names[k]);
  BOOST_TEST(t.same_contact_sets);
  BOOST_TEST(t.list_builds > 1);  // springs crossed list rebuilds
  BOOST_TEST(t.position_error <= 1e-9);
  BOOST_TEST(t.velocity_error <= 1e-9);
  BOOST_TEST(t.omega_error <= 1e-9);
  BOOST_TEST(t.history_error <= 1e-9);
}

// A hot dense flow for every feature set over 1000 steps (chaotic beyond that: see the header).
BOOST_DATA_TEST_CASE(thousand_steps_of_a_hot_flow_agree_for_every_feature_set,
                     bdata::xrange(static_cast<int>(compare::standard_laws().size())), law_index) {
  const auto named = compare::standard_laws()[law_index];
  const Snapshot s = compare::dense_random_spheres(compare::hot_flow_spec());
  const auto mass = sphere_masses(s.particles, 1.0);
  const auto t = compare::compare_trajectories(s, mass, named.law, 0.02, 1000, 0.1, 2, 0);
  BOOST_TEST_INFO(named.name);
  BOOST_TEST(t.same_contact_sets);
  BOOST_TEST(t.list_builds > 10);
  BOOST_TEST(t.position_error <= 1e-9);
  BOOST_TEST(t.velocity_error <= 1e-9);
  BOOST_TEST(t.omega_error <= 1e-9);
  BOOST_TEST(t.history_error <= 1e-9);
}

BOOST_AUTO_TEST_CASE(history_follows_the_particles_when_their_arrays_are_reordered) {
  const Snapshot s = compare::dense_random_spheres(compare::relaxation_spec());
  const auto mass = sphere_masses(s.particles, 1.0);
  const auto t = compare::compare_trajectories(s, mass, law_named("all (mu_s = mu_r = mu_t = 0.3)"),
                                               0.02, 3000, 0.1, 2, 37);
  BOOST_TEST(t.same_contact_sets);
  BOOST_TEST(t.position_error <= 1e-9);
  BOOST_TEST(t.omega_error <= 1e-9);
  BOOST_TEST(t.history_error <= 1e-9);
}

// (N above kernel_pass_min_particles: below it both runs take the one-thread path)
BOOST_AUTO_TEST_CASE(one_and_two_threads_give_bitwise_identical_trajectories) {
  compare::DenseConfigSpec spec;
  spec.n = 2 * kernel_pass_min_particles;
  spec.phi = 0.62;
  spec.tilt = 0.3;
  spec.polydispersity = 0.2;
  spec.min_separation = 0.8;
  spec.speed = 0.2;
  const Snapshot s = compare::dense_random_spheres(spec);
  const auto mass = sphere_masses(s.particles, 1.0);
  const InteractionParams law = compare::standard_laws().back().law;
  auto run = [&](int threads) {
    Particles p = s.particles;
    fast::ContactKernel kernel(law, 0.1, threads);
    const ContactForces f = run_fast(kernel, s.box, p, mass, 0.02, 1000);
    BOOST_TEST(kernel.builds() > 1);
    return std::make_pair(p, f.virial);
  };
  const auto [p1, w1] = run(1);
  const auto [p2, w2] = run(2);
  BOOST_TEST(p1.position == p2.position);
  BOOST_TEST(p1.velocity == p2.velocity);
  BOOST_TEST(p1.omega == p2.omega);
  BOOST_TEST((w1 == w2));
}

// The near list (fast/contacts.hpp) only skips entries that cannot touch: trajectories with it
// and with a full scan every step are bitwise equal, in a relaxation (slow: the near list serves
// most steps) and a hot flow (it is remade often), for the sliding and the all-friction law.
BOOST_DATA_TEST_CASE(the_near_list_changes_no_bit_of_a_trajectory, bdata::xrange(2) * bdata::xrange(2),
                     flow, law_k) {
  const char* names[] = {"+ sliding (linear_history)", "all (mu_s = mu_r = mu_t = 0.3)"};
  const InteractionParams law = law_named(names[law_k]);
  const Snapshot s = compare::dense_random_spheres(flow == 0 ? compare::relaxation_spec()
                                                             : compare::hot_flow_spec());
  const auto mass = sphere_masses(s.particles, 1.0);
  const int steps = 1500;
  auto run = [&](bool near) {
    Particles p = s.particles;
    fast::ContactKernel kernel(law, 0.1, 2);
    if (!near) kernel.set_near_skin(0);
    const ContactForces f = run_fast(kernel, s.box, p, mass, 0.02, steps);
    return std::make_tuple(p, f, kernel.history(), kernel.near_steps(), kernel.builds());
  };
  const auto [p1, f1, h1, near1, builds1] = run(true);
  const auto [p0, f0, h0, near0, builds0] = run(false);
  BOOST_TEST_INFO(names[law_k] << (flow == 0 ? ", relaxation" : ", hot flow") << ": near list served "
                  << near1 << " of " << steps + 1 << " steps, " << builds1 << " list builds");
  BOOST_TEST(near0 == 0u);
  BOOST_TEST(near1 > (flow == 0 ? steps / 2 : 10));
  BOOST_TEST(builds1 == builds0);
  BOOST_TEST(p1.position == p0.position);
  BOOST_TEST(p1.velocity == p0.velocity);
  BOOST_TEST(p1.omega == p0.omega);
  BOOST_TEST(f1.force == f0.force);
  BOOST_TEST(f1.torque == f0.torque);
  BOOST_TEST((f1.virial == f0.virial));
  BOOST_TEST(f1.n_contacts == f0.n_contacts);
  BOOST_REQUIRE(h1.size() == h0.size());
  bool same_history = true;
  for (std::size_t r = 0; r < h1.size(); ++r) {
    same_history = same_history && h1[r].id_i == h0[r].id_i && h1[r].id_j == h0[r].id_j &&
                   h1[r].xi_twist == h0[r].xi_twist;
    for (int c = 0; c < 3; ++c)
      same_history = same_history && h1[r].xi[c] == h0[r].xi[c] && h1[r].xi_roll[c] == h0[r].xi_roll[c];
  }
  BOOST_TEST(same_history);
}

// A checkpoint (state, forces, springs, list reference positions) continued by a new kernel
// equals the uninterrupted run bit for bit, in a hot flow whose list is rebuilt many times.
BOOST_AUTO_TEST_CASE(a_run_continued_from_a_checkpoint_is_bitwise_the_uninterrupted_run) {
  compare::DenseConfigSpec spec = compare::gate_config(0);
  spec.n = 400;
  spec.min_separation = 0.8;
  spec.speed = 0.3;
  const Snapshot s = compare::dense_random_spheres(spec);
  const auto mass = sphere_masses(s.particles, 1.0);
  const InteractionParams law = compare::standard_laws().back().law;
  const double dt = 0.02;
  auto advance = [&](fast::ContactKernel& kernel, Particles& p, long steps, bool setup) {
    run_fast(kernel, s.box, p, mass, dt, steps, setup);
  };
  Particles whole = s.particles;
  fast::ContactKernel a(law, 0.1, 2);
  advance(a, whole, 300, true);
  BOOST_TEST(a.builds() > 5);
  Particles part = s.particles;
  fast::ContactKernel b(law, 0.1, 1);
  advance(b, part, 120, true);
  fast::ContactKernel c(law, 0.1, 2);  // a new process: only what a checkpoint holds
  c.set_history(b.history());
  c.set_list_reference(b.list_reference_positions());
  advance(c, part, 180, false);
  BOOST_TEST(whole.position == part.position);
  BOOST_TEST(whole.velocity == part.velocity);
  BOOST_TEST(whole.omega == part.omega);
  const auto ha = a.history(), hc = c.history();
  BOOST_REQUIRE(ha.size() == hc.size());
  bool same = true;
  for (std::size_t k = 0; k < ha.size(); ++k)
    same = same && ha[k].id_i == hc[k].id_i && ha[k].id_j == hc[k].id_j &&
           std::equal(ha[k].xi, ha[k].xi + 3, hc[k].xi) && ha[k].xi_twist == hc[k].xi_twist;
  BOOST_TEST(same);
}

// compare::wall_config(): a bed between a floor and a ceiling (z not periodic, tilted in every
// plane), frictional walls with the pair law or frictionless walls, gravity.
BOOST_DATA_TEST_CASE(one_evaluation_with_walls_and_gravity_agrees_for_every_feature_set,
                     bdata::xrange(static_cast<int>(compare::standard_laws().size())) * bdata::xrange(2),
                     law_index, frictional) {
  const auto named = compare::standard_laws()[law_index];
  const Snapshot s = compare::dense_random_spheres(compare::wall_config());
  const auto mass = sphere_masses(s.particles, 1.0);
  const auto c = compare::compare_contact_forces(s, mass, compare::wall_scene(named.law, s, frictional), 2);
  BOOST_TEST_INFO(named.name << (frictional ? ", frictional walls" : ", frictionless walls"));
  BOOST_TEST(c.contacts_reference > s.particles.size());
  BOOST_TEST(c.wall_contacts_reference > 10u);
  BOOST_TEST(c.same_contact_set);
  BOOST_TEST(c.force_error <= 1e-12);
  BOOST_TEST(c.torque_error <= 1e-12);
  BOOST_TEST(c.virial_error <= 1e-12);
  BOOST_TEST(c.particle_virial_error <= 1e-12);
}

// A hot bed between walls under gravity, every feature set, 1000 steps; and re-ordering every
// 37 steps (the wall springs must follow the particles by id too).
BOOST_DATA_TEST_CASE(thousand_steps_between_walls_agree_for_every_feature_set,
                     bdata::xrange(static_cast<int>(compare::standard_laws().size())), law_index) {
  const auto named = compare::standard_laws()[law_index];
  const Snapshot s = compare::dense_random_spheres(compare::wall_config());
  const auto mass = sphere_masses(s.particles, 1.0);
  const auto t = compare::compare_trajectories(s, mass, compare::wall_scene(named.law, s, true), 0.02,
                                               1000, 0.1, 2, law_index % 2 ? 37 : 0);
  BOOST_TEST_INFO(named.name);
  BOOST_TEST(t.same_contact_sets);
  BOOST_TEST(t.list_builds > 5);
  BOOST_TEST(t.position_error <= 1e-9);
  BOOST_TEST(t.velocity_error <= 1e-9);
  BOOST_TEST(t.omega_error <= 1e-9);
  BOOST_TEST(t.history_error <= 1e-9);
}

// An open bed (floor only) with one sphere thrown 1e6 diameters up: the cell layers span the
// particles' z range, capped at a few cells per particle, so the list stays small and correct.
BOOST_AUTO_TEST_CASE(a_sphere_far_above_an_open_bed_keeps_the_cell_grid_small) {
  Snapshot s = compare::dense_random_spheres(compare::wall_config());
  s.particles.position[3 * 7 + 2] = 1e6;
  const auto mass = sphere_masses(s.particles, 1.0);
  sim::SceneLaw law = compare::wall_scene(compare::standard_laws()[4].law, s, true);
  law.walls.upper = false;
  const auto c = compare::compare_contact_forces(s, mass, law, 2);
  BOOST_TEST(c.same_contact_set);
  BOOST_TEST(c.force_error <= 1e-12);
  BOOST_TEST(c.contacts_reference > s.particles.size());
}

BOOST_AUTO_TEST_CASE(one_and_two_threads_are_bitwise_identical_between_walls) {
  compare::DenseConfigSpec spec = compare::wall_config();
  spec.n = 3000;
  const Snapshot s = compare::dense_random_spheres(spec);
  const auto mass = sphere_masses(s.particles, 1.0);
  const sim::SceneLaw law = compare::wall_scene(compare::standard_laws().back().law, s, true);
  auto run = [&](int threads) {
    Particles p = s.particles;
    auto engine = sim::make_scene_forces("fast", law, 0.1, threads);
    ContactForces f;
    bool update = false;
    auto forces = [&](Particles& q) {
      engine->compute(s.box, q, mass, 0.02, update, f);
      q.force = f.force;
      q.torque = f.torque;
    };
    forces(p);
    update = true;
    for (int step = 0; step < 300; ++step) sim::velocity_verlet_step(p, mass, 0.02, forces);
    BOOST_TEST(f.n_wall_contacts > 0u);
    return std::make_tuple(p, f.virial, f.wall_force, engine->wall_history().size());
  };
  const auto [p1, w1, fw1, h1] = run(1);
  const auto [p2, w2, fw2, h2] = run(2);
  BOOST_TEST(p1.position == p2.position);
  BOOST_TEST(p1.velocity == p2.velocity);
  BOOST_TEST(p1.omega == p2.omega);
  BOOST_TEST((w1 == w2));
  BOOST_TEST((fw1 == fw2));
  BOOST_TEST(h1 == h2);
}

BOOST_AUTO_TEST_CASE(a_box_too_small_for_the_cutoff_is_refused_with_the_widths) {
  compare::DenseConfigSpec spec;
  spec.n = 8;
  spec.phi = 0.3;
  const Snapshot s = compare::dense_random_spheres(spec);  // L ~ 2.4 < 2 (1 + skin)
  const auto mass = sphere_masses(s.particles, 1.0);
  fast::ContactKernel kernel(compare::standard_laws()[0].law, 0.3);
  ContactForces f;
  try {
    kernel.compute(s.box, s.particles, mass, 0.01, false, f);
    BOOST_FAIL("no error");
  } catch (const InputError& e) {
    const std::string what = e.what();
    BOOST_TEST(what.find("box too small") != std::string::npos);
    BOOST_TEST(what.find("perpendicular width") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(an_image_shift_beyond_16_bits_is_refused_with_a_message) {
  // The list stores image shifts as int16: a particle 40000 box lengths away (an unwrapped
  // position after a very long flow) is refused, not silently wrapped around.
  Snapshot s = compare::dense_random_spheres(compare::gate_config(1));
  s.particles.position[0] += 40000 * s.box.lx();
  const auto mass = sphere_masses(s.particles, 1.0);
  fast::ContactKernel kernel(compare::standard_laws()[0].law, 0.1);
  ContactForces f;
  try {
    kernel.compute(s.box, s.particles, mass, 0.01, false, f);
    BOOST_FAIL("no error");
  } catch (const NumericalError& e) {
    BOOST_TEST(std::string(e.what()).find("32767 box lengths") != std::string::npos);
  }
  // 30000 box lengths still work. The coordinate (~2e5) carries an absolute rounding of ~3e-11,
  // which both kernels turn into separations differently: force errors ~1e-11 of the largest
  // force (measured 2e-11), hence 1e-9 here, not the gate's 1e-12.
  Snapshot t = compare::dense_random_spheres(compare::gate_config(1));
  t.particles.position[0] += 30000 * t.box.lx();
  const auto c = compare::compare_contact_forces(t, mass, compare::standard_laws()[0].law, 2);
  BOOST_TEST(c.same_contact_set);
  BOOST_TEST(c.force_error <= 1e-9);
}

BOOST_AUTO_TEST_CASE(library_check_passes_for_the_paper_scene_and_reports_both_kernels) {
  const Scene scene = read_scene(std::string(JAMPACK_SOURCE_DIR) + "/cases/jam_all0.3.toml");
  const auto k = compare::check_contact_kernel(sim::SceneLaw(scene), scene.particles, scene.dt, 300, 500, 2);
  BOOST_TEST(k.forces.same_contact_set);
  BOOST_TEST(k.forces.contacts_reference > 300u);
  BOOST_TEST(k.trajectory.position_error <= 1e-9);
  BOOST_TEST(k.trajectory.seconds_fast > 0);
  BOOST_TEST(k.trajectory.seconds_reference > 0);
}

BOOST_AUTO_TEST_CASE(library_check_with_walls_and_gravity_runs_on_a_bed_sample) {
  Scene scene = read_scene(std::string(JAMPACK_SOURCE_DIR) + "/cases/jam_all0.3.toml");
  scene.walls.lower = true;
  scene.walls.z_lower = -3;
  scene.walls.law = scene.interaction;
  scene.walls.law.tangential = Tangential::none;  // the paper's frictionless floor
  scene.walls.law.rolling = Rolling::none;
  scene.walls.law.twisting = Twisting::none;
  scene.gravity[2] = -1e-3;
  const auto k = compare::check_contact_kernel(sim::SceneLaw(scene), scene.particles, scene.dt, 300, 300, 2);
  BOOST_TEST(k.forces.same_contact_set);
  BOOST_TEST(k.forces.wall_contacts_reference > 10u);  // the sample has its own walls
  BOOST_TEST(k.trajectory.position_error <= 1e-9);
}

BOOST_AUTO_TEST_SUITE_END()
