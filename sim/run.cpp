#include "sim/run.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "sim/spatial_sort.hpp"
#include "sim/verlet.hpp"

namespace jampack::sim {

namespace {
// The particles, masses, list reference and the last force call's per-particle numbers together.
void permute_state(RunState& s, const std::vector<std::size_t>& order) {
  permute(s.snapshot, s.mass, order);
  ContactForces& f = s.forces;
  permute_rows(f.force, order, 3);
  permute_rows(f.torque, order, 3);
  permute_rows(f.contacts, order, 1);
  permute_rows(f.particle_virial, order, 9);
}
}  // namespace

Run::Run(const SceneLaw& law, double dt, const std::string& kernel, double skin, int threads,
         RunState& state, double max_radius)
    : law_(law), dt_(dt), skin_(skin), state_(state),
      engine_(make_scene_forces(kernel, law, skin, threads)), rotation_(law.has_torque()) {
  Snapshot& s = state_.snapshot;
  if (!s.contact_history.empty() || !s.wall_history.empty()) {
    engine_->set_history(s.contact_history);
    engine_->set_wall_history(s.wall_history);
  }
  sort_cell_size_ = std::max(sort_cell_size(s.particles, skin), 2 * max_radius + skin);
  // The list of the run this state came from, if written with the same skin: the continued run
  // then rebuilds exactly that list (and re-sorts at exactly the same steps).
  // (Not after a pour's insertion, whose new spheres the list has not seen: the uninterrupted run
  // rebuilds from the current positions at its next force call, as this one then does.)
  const bool list_taken_over = !s.list_reference_position.empty() && s.list_skin == skin &&
                               s.list_reference_position.size() == s.particles.position.size();
  std::vector<double> list_box;
  if (list_taken_over) {
    const auto box = s.run_state.find("list_box");  // a checkpoint's (sim/checkpoint.hpp)
    if (box != s.run_state.end()) list_box = box->second;
  }
  // Invariant: the particles are in the canonical order of the current list, cell order (by id
  // within a cell: sim/spatial_sort.hpp) of the positions the list was built from, in the box it
  // was built in; compute_forces re-sorts before every build from current positions. A state is
  // put in that order here, whatever order its file had, so that a run continued from a file
  // (written in id order) takes the same order, list and sums as the run that did not stop, and
  // each thread's static particle range is its slabs' range. The reference kernel keeps no list:
  // its order is by id.
  std::vector<std::size_t> order;
  if (!engine_->orders_by_cell())
    order = id_order(s.particles);
  else if (list_taken_over)
    order = cell_order(list_box.size() == 12 ? list_box_from_record(list_box) : s.box,
                       s.list_reference_position, s.particles.id, sort_cell_size_);
  else
    order = cell_order(s.box, s.particles, sort_cell_size_);
  permute_state(state_, order);
  if (list_taken_over) engine_->set_list_reference(s.list_reference_position, list_box);
}

void StepHooks::first_kick(RunState& s, double dt, Rotation rotation) {
  half_kick(s.snapshot.particles, s.mass, dt, rotation);
}
void StepHooks::second_kick(RunState& s, double dt, Rotation rotation) {
  half_kick(s.snapshot.particles, s.mass, dt, rotation);
}
void StepHooks::drift(RunState& s, double dt) { sim::drift(s.snapshot.particles, dt); }

void Run::compute_forces(bool update) {
  Snapshot& s = state_.snapshot;
  Particles& p = s.particles;
  // Before every list build from current positions: re-order the particles by cell (cache
  // locality; the springs follow by id). A function of the state only, so deterministic.
  if (engine_->will_rebuild_from_current(s.box, p))
    permute(p, state_.mass, cell_order(s.box, p, sort_cell_size_));
  ContactForces& f = state_.forces;
  engine_->set_box_rate(state_.box_rate);
  engine_->compute(s.box, p, state_.mass, dt_, update, f);
  std::swap(p.force, f.force);
  std::swap(p.torque, f.torque);
}

void Run::setup(StepHooks* hooks) {
  compute_forces(false);
  if (hooks) hooks->post_force(state_);
}

void Run::step(StepHooks* hooks) {
  Particles& p = state_.snapshot.particles;
  const Rotation rotation = rotation_ ? Rotation::on : Rotation::off;
  if (hooks) hooks->first_kick(state_, dt_, rotation);
  else half_kick(p, state_.mass, dt_, rotation);
  if (hooks) hooks->drift(state_, dt_);
  else drift(p, dt_);
  compute_forces(true);
  if (hooks) hooks->post_force(state_);
  if (hooks) hooks->second_kick(state_, dt_, rotation);
  else half_kick(p, state_.mass, dt_, rotation);
  if (hooks) hooks->end_of_step(state_);
  state_.snapshot.step += 1;  // the caller keeps the time (t0 + steps dt, not a running sum)
}

void Run::store_springs() {
  Snapshot& s = state_.snapshot;
  s.contact_history = engine_->history();
  s.wall_history = engine_->wall_history();
  s.list_reference_position = engine_->list_reference();
  s.list_skin = s.list_reference_position.empty() ? 0.0 : skin_;
}

void check_blow_up(const Snapshot& s, const ContactForces& f, double max_overlap, long step,
                   double dt, const std::string& overlap_option) {
  const Particles& p = s.particles;
  const long n = static_cast<long>(p.size());
  // x - x is +0 for every finite x and NaN for an infinity or a NaN, so the sum is 0 exactly when
  // every value is finite: one vectorised pass.
  const double *x = p.position.data(), *v = p.velocity.data(), *w = p.omega.data(),
               *F = p.force.data();
  double poison = 0;
  const int team = particle_pass_team(n);
  if (team > 1) {
#pragma omp parallel for simd num_threads(team) reduction(+ : poison) schedule(static)
    for (long k = 0; k < 3 * n; ++k) poison += ((x[k] - x[k]) + (v[k] - v[k])) + ((w[k] - w[k]) + (F[k] - F[k]));
  } else {
#pragma omp simd reduction(+ : poison)
    for (long k = 0; k < 3 * n; ++k) poison += ((x[k] - x[k]) + (v[k] - v[k])) + ((w[k] - w[k]) + (F[k] - F[k]));
  }
  if (!(poison == 0))  // find the first culprit for the message
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const double xi = p.position[3 * i + c], vi = p.velocity[3 * i + c],
                     wi = p.omega[3 * i + c], Fi = p.force[3 * i + c];
        if (!std::isfinite(xi) || !std::isfinite(vi) || !std::isfinite(wi) || !std::isfinite(Fi))
          throw NumericalError(fmt::format(
              "blow-up at step {}: particle id {} has a non-finite position, velocity, spin or "
              "force; reduce dt (now {}) or check the contact parameters",
              step, p.id[i], dt));
      }
  if (max_overlap > 0 && f.max_overlap_ratio > max_overlap)
    throw NumericalError(fmt::format(
        "blow-up at step {}: an overlap reached {:.3g} of the smaller radius (limit {} {}); "
        "reduce dt (now {}) or raise the stiffness, or raise {} if the scene starts that "
        "overlapped",
        step, f.max_overlap_ratio, overlap_option, max_overlap, dt, overlap_option));
}

}  // namespace jampack::sim
