#include <omp.h>
#include "compare/contacts_compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <random>
#include <unordered_map>

#include "core/errors.hpp"
#include "sim/spatial_sort.hpp"
#include "sim/run.hpp"

namespace jampack::compare {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double max_abs(const std::vector<double>& a) {
  double m = 0;
  for (double x : a) m = std::max(m, std::abs(x));
  return m;
}

double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// max_i |a_i - b_i| / max|a| (absolute if a is all zero)
double relative_error(const std::vector<double>& a, const std::vector<double>& b) {
  const double d = max_abs_difference(a, b);
  const double scale = max_abs(a);
  return scale > 0 ? d / scale : d;
}

// Paper parameters (shared/lammps/in.jam, cases/jam_all0.3.toml).
InteractionParams hooke() {
  InteractionParams p;
  p.kn = 1.0;
  p.damping = Damping::mass_velocity;
  p.gamma_n = 0.5;
  return p;
}
InteractionParams with_sliding(InteractionParams p) {
  p.tangential = Tangential::linear_history;
  p.kt = 2.0 / 7.0;
  p.xgamma_t = 0.5;
  p.mu_s = 0.3;
  return p;
}
InteractionParams with_rolling(InteractionParams p) {
  p.rolling = Rolling::sds;
  p.k_roll = 2.0 / 7.0;
  p.gamma_roll = 0.125;
  p.mu_roll = 0.3;
  return p;
}
InteractionParams with_twisting(InteractionParams p) {
  p.twisting = Twisting::sds;
  p.k_twist = 0.017857142857142856;
  p.gamma_twist = 0.0078125;
  p.mu_twist = 0.075;
  return p;
}

}  // namespace

std::vector<NamedLaw> standard_laws() {
  std::vector<NamedLaw> c;
  c.push_back({"normal (mass_velocity)", hooke()});
  InteractionParams v = hooke();
  v.damping = Damping::velocity;
  c.push_back({"normal (velocity)", v});
  InteractionParams ve = hooke();
  ve.damping = Damping::viscoelastic;
  ve.limit_damping = true;
  c.push_back({"normal (viscoelastic, limit_damping)", ve});
  InteractionParams e = hooke();
  e.damping = Damping::coeff_restitution;
  e.restitution = 0.5;
  c.push_back({"normal (coeff_restitution)", e});
  c.push_back({"+ sliding (linear_history)", with_sliding(hooke())});
  InteractionParams nh = with_sliding(hooke());
  nh.tangential = Tangential::linear_nohistory;
  c.push_back({"+ sliding (linear_nohistory)", nh});
  c.push_back({"+ sliding + rolling", with_rolling(with_sliding(hooke()))});
  c.push_back({"+ sliding + twisting (sds)", with_twisting(with_sliding(hooke()))});
  InteractionParams mar = with_sliding(hooke());
  mar.twisting = Twisting::marshall;
  c.push_back({"+ sliding + twisting (marshall)", mar});
  c.push_back({"all (mu_s = mu_r = mu_t = 0.3)", with_twisting(with_rolling(with_sliding(hooke())))});
  return c;
}

DenseConfigSpec gate_config(int k) {
  DenseConfigSpec s;
  s.n = 250;
  if (k == 0) {
    s.phi = 0.55;
    s.tilt = 0.5;
    s.polydispersity = 0.3;
    s.seed = 11;
  } else {
    s.phi = 0.70;
    s.tilt = -0.45;
    s.min_separation = 0.6;
    s.seed = 12;
  }
  return s;
}

std::string gate_config_name(int k) {
  return k == 0 ? "phi 0.55, tilt 0.5, 30% polydisperse" : "phi 0.70, tilt -0.45, monodisperse";
}

DenseConfigSpec hot_flow_spec() {
  DenseConfigSpec s = gate_config(0);
  s.n = 150;
  s.min_separation = 0.8;
  s.speed = 0.2;
  return s;
}

DenseConfigSpec relaxation_spec() {
  DenseConfigSpec s = hot_flow_spec();
  s.phi = 0.70;
  s.speed = 0.0;
  return s;
}

DenseConfigSpec wall_config() {
  DenseConfigSpec s;
  s.n = 200;
  s.phi = 0.55;
  s.tilt = 0.3;
  s.polydispersity = 0.2;
  s.min_separation = 0.7;
  s.speed = 0.1;
  s.seed = 13;
  s.walls = true;
  return s;
}

sim::SceneLaw wall_scene(const InteractionParams& pair, const Snapshot& bed, bool frictional_walls) {
  sim::SceneLaw law(pair);
  law.walls.lower = law.walls.upper = true;
  law.walls.z_lower = bed.box.zlo();
  law.walls.z_upper = bed.box.zhi();
  law.walls.law = pair;
  if (!frictional_walls) {
    law.walls.law.tangential = Tangential::none;
    law.walls.law.rolling = Rolling::none;
    law.walls.law.twisting = Twisting::none;
  }
  law.gravity = Eigen::Vector3d(0, 0, -0.05);
  return law;
}

Snapshot dense_random_spheres(const DenseConfigSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, spec.speed / std::sqrt(3.0));
  Snapshot s;
  Particles& p = s.particles;
  p.resize(spec.n);
  p.radius.resize(spec.n);
  double volume = 0;
  for (auto& r : p.radius) {
    r = 0.5 * spec.diameter * (1 + spec.polydispersity * (2 * uni(rng) - 1));
    volume += 4.0 / 3.0 * M_PI * r * r * r;
  }
  const double L = std::cbrt(volume / spec.phi);  // cell volume L^3 whatever the tilt
  s.box = Box::from_lammps(0, L, 0, L, 0, L, spec.tilt * L, -spec.tilt * L, spec.tilt * L);
  const double min_d = spec.min_separation * spec.diameter;
  for (std::size_t i = 0; i < spec.n; ++i) {
    Eigen::Vector3d x;
    for (int attempt = 0;; ++attempt) {
      if (attempt > 100000)
        throw NumericalError("dense_random_spheres: cannot place the spheres at this separation");
      const double margin = spec.walls ? 0.5 * min_d / L : 0.0;  // from each wall, fractional
      x = s.box.to_cartesian(
          Eigen::Vector3d(uni(rng), uni(rng), margin + (1 - 2 * margin) * uni(rng)));
      bool ok = true;
      for (std::size_t j = 0; j < i && ok; ++j) {
        const Eigen::Vector3d xj(p.position[3 * j], p.position[3 * j + 1], p.position[3 * j + 2]);
        ok = s.box.minimum_image(x - xj, !spec.walls).norm() >= min_d;
      }
      if (ok) break;
    }
    for (int c = 0; c < 3; ++c) p.position[3 * i + c] = x(c);
  }
  // Every third particle by a lattice vector: positions outside the cell, as after integration.
  std::uniform_int_distribution<int> shift(-1, 1);
  for (std::size_t i = 0; i < spec.n; i += 3) {
    Eigen::Vector3d n_img(shift(rng), shift(rng), shift(rng));
    if (spec.walls) n_img(2) = 0;  // no images along a non-periodic z
    const Eigen::Vector3d d = s.box.matrix() * n_img;
    for (int c = 0; c < 3; ++c) p.position[3 * i + c] += d(c);
  }
  if (spec.walls) s.periodic = {true, true, false};
  p.density.assign(spec.n, spec.density);
  p.velocity.resize(3 * spec.n);
  p.omega.resize(3 * spec.n);
  for (auto& v : p.velocity) v = gauss(rng);
  for (auto& w : p.omega) w = gauss(rng) / (0.5 * spec.diameter);
  p.force.assign(3 * spec.n, 0.0);
  p.torque.assign(3 * spec.n, 0.0);
  return s;
}

namespace {

// Whether two sorted history exports name the same contacts (pairs, or wall contacts by id).
bool same_keys(const std::vector<ContactHistoryRecord>& a, const std::vector<ContactHistoryRecord>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].id_i != b[k].id_i || a[k].id_j != b[k].id_j) return false;
  return true;
}

// max |spring difference| and max |spring| over the records both exports share (matched by key);
// returns false if the key sets differ.
bool spring_difference(const std::vector<ContactHistoryRecord>& ref,
                       const std::vector<ContactHistoryRecord>& fst, double& diff, double& scale) {
  if (!same_keys(ref, fst)) return false;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      diff = std::max({diff, std::abs(ref[k].xi[c] - fst[k].xi[c]),
                       std::abs(ref[k].xi_roll[c] - fst[k].xi_roll[c])});
      scale = std::max({scale, std::abs(ref[k].xi[c]), std::abs(ref[k].xi_roll[c])});
    }
    diff = std::max(diff, std::abs(ref[k].xi_twist - fst[k].xi_twist));
    scale = std::max(scale, std::abs(ref[k].xi_twist));
  }
  return true;
}

}  // namespace

ContactComparison compare_contact_forces(const Snapshot& s, const std::vector<double>& mass,
                                         const sim::SceneLaw& law, int threads) {
  ContactComparison c;
  const double skin = 0.1 * *std::max_element(s.particles.radius.begin(), s.particles.radius.end());
  auto reference = sim::make_scene_forces("reference", law, skin, threads);
  auto fast = sim::make_scene_forces("fast", law, skin, threads);
  reference->set_per_particle_virial(true);
  fast->set_per_particle_virial(true);
  ContactForces ref, fst;
  auto t0 = Clock::now();
  reference->compute(s.box, s.particles, mass, 0.0, false, ref);
  c.seconds_reference = seconds_since(t0);
  t0 = Clock::now();
  fast->compute(s.box, s.particles, mass, 0.0, false, fst);
  c.seconds_fast = seconds_since(t0);
  c.contacts_reference = ref.n_contacts;
  c.contacts_fast = fst.n_contacts;
  c.wall_contacts_reference = ref.n_wall_contacts;
  c.wall_contacts_fast = fst.n_wall_contacts;
  // Same pairs and the same spheres on the walls, not only the same counts: the touching
  // contacts are the history keys of both kernels.
  c.same_contact_set = ref.contacts == fst.contacts && ref.n_contacts == fst.n_contacts &&
                       ref.n_wall_contacts == fst.n_wall_contacts &&
                       same_keys(reference->history(), fast->history()) &&
                       same_keys(reference->wall_history(), fast->wall_history());
  c.force_error = relative_error(ref.force, fst.force);
  c.torque_error = relative_error(ref.torque, fst.torque);
  const double vscale = ref.virial.cwiseAbs().maxCoeff();
  c.virial_error = (ref.virial - fst.virial).cwiseAbs().maxCoeff() / (vscale > 0 ? vscale : 1.0);
  c.particle_virial_error = relative_error(ref.particle_virial, fst.particle_virial);
  // The per-particle virials add up to the total (both kernels).
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) sum(a, b) += fst.particle_virial[9 * i + 3 * a + b];
  c.particle_virial_sum_error = (sum - fst.virial).cwiseAbs().maxCoeff() / (vscale > 0 ? vscale : 1.0);
  return c;
}

TrajectoryComparison compare_trajectories(const Snapshot& s, const std::vector<double>& mass,
                                          const sim::SceneLaw& law, double dt, long steps,
                                          double skin, int threads, long resort_every) {
  TrajectoryComparison t;
  t.steps = steps;
  // Both kernels under the stepper of every run (sim::Run: `jampack nve`, the protocol stages),
  // from the same state. The reference run keeps id order; the fast run re-sorts its particles by
  // cell at list builds (and, with resort_every, by a random permutation), so the two are compared
  // through the ids.
  sim::RunState ref, fast;
  ref.snapshot = fast.snapshot = s;
  ref.mass = fast.mass = mass;
  sim::Run run_ref(law, dt, "reference", skin, threads, ref);
  sim::Run run_fast(law, dt, "fast", skin, threads, fast);
  const std::size_t n = s.particles.size();
  std::vector<std::size_t> where(n);  // where[i]: the fast run's index of the reference run's particle i
  std::vector<std::int64_t> ids_ref, ids_fast;
  auto follow_ids = [&] {
    const Particles& pr = ref.snapshot.particles;
    const Particles& pf = fast.snapshot.particles;
    if (pr.id == ids_ref && pf.id == ids_fast) return;
    ids_ref = pr.id;
    ids_fast = pf.id;
    std::unordered_map<std::int64_t, std::size_t> index_of_id;
    index_of_id.reserve(n);
    for (std::size_t k = 0; k < n; ++k) index_of_id[pf.id[k]] = k;
    for (std::size_t i = 0; i < n; ++i) where[i] = index_of_id.at(pr.id[i]);
  };
  auto contacts_agree = [&] {
    follow_ids();
    if (ref.forces.n_wall_contacts != fast.forces.n_wall_contacts) return false;
    for (std::size_t i = 0; i < n; ++i)
      if (ref.forces.contacts[i] != fast.forces.contacts[where[i]]) return false;
    return true;
  };
  std::mt19937_64 rng(7);
  double v_scale = max_abs(s.particles.velocity), w_scale = max_abs(s.particles.omega);  // largest during the run
  auto t0 = Clock::now();
  run_ref.setup();  // the first force call of a run does not advance the springs (LAMMPS setup)
  t.seconds_reference += seconds_since(t0);
  t0 = Clock::now();
  run_fast.setup();
  t.seconds_fast += seconds_since(t0);
  t.same_contact_sets = contacts_agree();
  for (long step = 0; step < steps; ++step) {
    t0 = Clock::now();
    run_ref.step();
    t.seconds_reference += seconds_since(t0);
    v_scale = std::max(v_scale, max_abs(ref.snapshot.particles.velocity));
    w_scale = std::max(w_scale, max_abs(ref.snapshot.particles.omega));
    if (resort_every > 0 && (step + 1) % resort_every == 0) {
      // A permutation the run did not choose: the kernel must follow its springs by id.
      std::vector<std::size_t> perm(n);
      std::iota(perm.begin(), perm.end(), 0);
      std::shuffle(perm.begin(), perm.end(), rng);
      sim::permute(fast.snapshot, fast.mass, perm);
    }
    t0 = Clock::now();
    run_fast.step();
    t.seconds_fast += seconds_since(t0);
    t.same_contact_sets = contacts_agree() && t.same_contact_sets;
  }
  follow_ids();
  const Particles& pr = ref.snapshot.particles;
  const Particles& pf = fast.snapshot.particles;
  double dx = 0, dv = 0, dw = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const std::size_t a = 3 * i + c, b = 3 * where[i] + c;
      dx = std::max(dx, std::abs(pr.position[a] - pf.position[b]));
      dv = std::max(dv, std::abs(pr.velocity[a] - pf.velocity[b]));
      dw = std::max(dw, std::abs(pr.omega[a] - pf.omega[b]));
    }
  const double size = 2 * *std::max_element(pr.radius.begin(), pr.radius.end());
  t.position_error = dx / size;
  t.velocity_error = dv / std::max(v_scale, 1e-300);
  t.omega_error = dw / std::max(w_scale, 1e-300);
  // Springs, contact by contact (pairs and walls).
  run_ref.store_springs();
  run_fast.store_springs();
  double dh = 0, hscale = 0;
  if (!spring_difference(ref.snapshot.contact_history, fast.snapshot.contact_history, dh, hscale) ||
      !spring_difference(ref.snapshot.wall_history, fast.snapshot.wall_history, dh, hscale))
    t.same_contact_sets = false;
  t.history_error = hscale > 0 ? dh / hscale : dh;
  t.list_builds = run_fast.list_builds();
  return t;
}

std::vector<DtErrorRow> dt_error_sweep(const InteractionParams& law, double total_time,
                                       const std::vector<double>& tc_factors, std::size_t n,
                                       int threads) {
  DenseConfigSpec spec;
  spec.n = n;
  spec.phi = 0.70;
  spec.tilt = 0.3;
  spec.polydispersity = 0.2;
  spec.min_separation = 0.8;
  spec.speed = 0.0;
  spec.seed = 5;
  const Snapshot s0 = dense_random_spheres(spec);
  const std::vector<double> mass = sphere_masses(s0.particles, spec.density);
  // Contact time of two of the lightest spheres (m_eff = m/2); viscoelastic damping is taken
  // undamped here.
  const double m = *std::min_element(mass.begin(), mass.end());
  InteractionParams linear = law;
  if (linear.damping == Damping::viscoelastic) linear.damping = Damping::velocity, linear.gamma_n = 0;
  const double t_c = linear_contact(law.kn, normal_gamma(linear, 0.5 * m), 0.5 * m).contact_time;
  auto run = [&](double dt, double* seconds) {
    sim::RunState state;
    state.snapshot = s0;
    state.mass = mass;
    const auto t0 = Clock::now();
    sim::Run r(sim::SceneLaw(law), dt, "fast", 0.1 * spec.diameter, threads, state);
    r.setup();
    const long steps = std::lround(total_time / dt);
    for (long k = 0; k < steps; ++k) r.step();
    if (seconds) *seconds = seconds_since(t0);
    // Back in id order (the run re-sorts by cell), so runs at different dt compare particle by particle.
    Particles p = state.snapshot.particles;
    sim::permute(p, state.mass, sim::id_order(p));
    return p;
  };
  const double finest = *std::max_element(tc_factors.begin(), tc_factors.end());
  const Particles truth = run(t_c / finest / 16, nullptr);
  std::vector<DtErrorRow> rows;
  for (double f : tc_factors) {
    DtErrorRow r;
    r.dt = t_c / f;
    r.dt_over_tc = 1 / f;
    r.steps = std::lround(total_time / r.dt);
    const Particles p = run(r.dt, &r.seconds);
    r.position_error = max_abs_difference(truth.position, p.position) / spec.diameter;
    r.velocity_error = max_abs_difference(truth.velocity, p.velocity);
    rows.push_back(r);
  }
  return rows;
}

std::string ContactTolerances::failure(const ContactComparison& c, bool need_walls) const {
  if (!c.same_contact_set) return "different contact sets at step 0";
  if (need_walls && c.wall_contacts_reference == 0) return "no wall contacts in the sample";
  for (auto [name, e] : {std::pair{"force", c.force_error}, std::pair{"torque", c.torque_error},
                         std::pair{"virial", c.virial_error}})
    if (!(e <= force)) return fmt::format("{} error {:.3g} > {:.3g}", name, e, force);
  return {};
}

std::string ContactTolerances::failure(const TrajectoryComparison& t) const {
  if (!t.same_contact_sets) return "different contact sets during the trajectory";
  for (auto [name, e] : {std::pair{"position", t.position_error},
                         std::pair{"velocity", t.velocity_error},
                         std::pair{"angular velocity", t.omega_error},
                         std::pair{"spring", t.history_error}})
    if (!(e <= trajectory))
      return fmt::format("{} error {:.3g} > {:.3g} after {} steps", name, e, trajectory, t.steps);
  return {};
}

std::string ContactTolerances::failure(const MovingBoxComparison& m) const {
  if (!m.same_contact_sets) return "different contact sets under the moving box";
  if (!(m.position_error <= trajectory))
    return fmt::format("position error {:.3g} > {:.3g} after {} steps under the moving box",
                       m.position_error, trajectory, m.steps);
  if (!(m.box_error <= trajectory))
    return fmt::format("box error {:.3g} > {:.3g} after {} steps under the moving box", m.box_error,
                       trajectory, m.steps);
  if (m.strain != 0) {  // the shear check: the tilt must have passed half its length and flipped
    if (!(std::fabs(m.strain) > 0.5) || m.flips < 1)
      return fmt::format("the sheared box reached strain {:.3g} with {} flips: the shear check checked no flip",
                         m.strain, m.flips);
    return {};
  }
  if (!(m.volume_change > 1e-6))
    return fmt::format("the box did not move (|dV/V| = {:.3g}): the moving-box check checked nothing",
                       m.volume_change);
  return {};
}

KernelCheck check_contact_kernel(const sim::SceneLaw& scene_law, const ParticleParams& particles,
                                 double dt, std::size_t n, long steps, int threads, bool moving_box,
                                 const ContactTolerances& tolerances, const StageSpec* shear) {
  const InteractionParams& law = scene_law.pair;
  DenseConfigSpec spec;
  spec.n = n;
  spec.diameter = particles.diameter;
  spec.density = particles.density;
  spec.phi = 0.64;
  spec.tilt = 0.3;
  spec.polydispersity = 0.2;
  spec.min_separation = 0.7;
  spec.speed = 0.05 * particles.diameter * std::sqrt(law.kn / particles.mass());
  spec.seed = 2026;
  spec.walls = scene_law.walls.any();
  const Snapshot s = dense_random_spheres(spec);
  const std::vector<double> mass = sphere_masses(s.particles, particles.density);
  // The sample's own walls, at its box's z faces, with the scene's wall law.
  sim::SceneLaw sample_law = scene_law;
  if (spec.walls) {
    sample_law.walls.lower = sample_law.walls.upper = true;
    sample_law.walls.z_lower = s.box.zlo();
    sample_law.walls.z_upper = s.box.zhi();
  }
  KernelCheck k;
  k.forces = compare_contact_forces(s, mass, sample_law, threads);
  k.trajectory = compare_trajectories(s, mass, sample_law, dt, steps, 0.1 * particles.diameter,
                                      threads, 0);
  std::string what = tolerances.failure(k.forces);
  if (what.empty()) what = tolerances.failure(k.trajectory);
  if (what.empty() && moving_box && !spec.walls) {
    try {
      k.moving_box = compare_moving_box(s, mass, sample_law, dt, steps, 0.1 * particles.diameter, threads);
      k.moving_box_checked = true;
      what = tolerances.failure(k.moving_box);
    } catch (const std::exception& e) {  // the sample's barostat run itself failed
      what = fmt::format("the moving-box run of the sample did not complete ({})", e.what());
    }
  }
  if (what.empty() && moving_box && shear && !spec.walls) {
    try {
      k.sheared_box = compare_moving_box(s, mass, sample_law, dt, steps, 0.1 * particles.diameter, threads, shear);
      k.sheared_box_checked = true;
      what = tolerances.failure(k.sheared_box);
    } catch (const std::exception& e) {
      what = fmt::format("the sheared-box run of the sample did not complete ({})", e.what());
    }
  }
  if (!what.empty())
    throw CheckFailed(fmt::format(
        "the fast contact kernel disagrees with the reference on a {}-particle sample of this "
        "scene: {}; not using it",
        n, what));
  return k;
}

TouchingPairs count_touching_pairs(const Box& box, const Particles& p, int threads) {
  const long n = static_cast<long>(p.size());
  std::size_t touching = 0, ambiguous = 0;
  const double w_min = box.perpendicular_widths().minCoeff();
#pragma omp parallel for num_threads(threads > 0 ? threads : omp_get_max_threads()) schedule(dynamic, 16) \
    reduction(+ : touching, ambiguous)
  for (long i = 0; i < n; ++i)
    for (long j = i + 1; j < n; ++j) {
      const Eigen::Vector3d d(p.position[3 * i] - p.position[3 * j], p.position[3 * i + 1] - p.position[3 * j + 1],
                              p.position[3 * i + 2] - p.position[3 * j + 2]);
      const double touch = p.radius[i] + p.radius[j];
      if (d.cwiseAbs().maxCoeff() > 2 * touch && w_min > 4 * touch &&
          (box.inverse() * d).cwiseAbs().maxCoeff() < 0.25)
        continue;  // far apart inside the cell: no image can touch
      const double r = box.minimum_image(d).norm();
      touching += r < touch;
      ambiguous += std::abs(r - touch) <= 1e-12 * touch;
    }
  return {touching, ambiguous};
}

}  // namespace jampack::compare
