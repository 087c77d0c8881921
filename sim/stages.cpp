#include "sim/stages.hpp"

#include <cmath>
#include <stdexcept>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "sim/kinetic.hpp"
#include "sim/parallel_pass.hpp"

namespace jampack::sim {

namespace {

// fix viscous: F_i -= gamma v_i (post_force; translation only, spins undamped).
class ViscousHooks : public StepHooks {
 public:
  explicit ViscousHooks(double gamma) : gamma_(gamma) {}
  void post_force(RunState& s) override {
    if (gamma_ == 0) return;
    Particles& p = s.snapshot.particles;
    const long n3 = static_cast<long>(3 * p.size());
    double* F = p.force.data();
    const double* v = p.velocity.data();
    const double gamma = gamma_;
    parallel_for(n3, particle_pass_team(n3 / 3), [=](long k) { F[k] -= gamma * v[k]; });
  }

 private:
  double gamma_;
};

class NoseHooverHooks : public StepHooks {
 public:
  NoseHooverHooks(const StageSpec& stage, double dt, NoseHooverState& state)
      : barostat_(stage, dt), state_(state) {}
  void setup(const RunState& s) { barostat_.setup(state_, s.snapshot.box, s.snapshot.particles.size()); }
  void first_kick(RunState& s, double dt, Rotation rotation) override {
    // K of the velocities as the last step left them (computed there), or of the stage's start.
    if (!have_kinetic_) kinetic_ = kinetic_sums(s.snapshot.particles, s.mass, true).tensor;
    barostat_.first_half_and_kick(state_, s.snapshot.box, s.snapshot.particles, s.mass, kinetic_,
                                  s.forces.virial, dt, rotation);
    have_kinetic_ = false;
  }
  void drift(RunState& s, double dt) override {
    barostat_.remap_drift_remap(state_, s.snapshot.box, s.snapshot.particles, dt);
  }
  void second_kick(RunState& s, double dt, Rotation rotation) override {
    kinetic_ = barostat_.kick_and_second_half(state_, s.snapshot.box, s.snapshot.particles, s.mass,
                                              s.forces.virial, dt, rotation);
    have_kinetic_ = true;
  }
  void end_of_step(RunState& s) override {
    flip_box_if_needed(s.snapshot.box, s.snapshot.particles);
  }

 private:
  NoseHooverBarostat barostat_;
  NoseHooverState& state_;
  Eigen::Matrix3d kinetic_ = Eigen::Matrix3d::Zero();
  bool have_kinetic_ = false;  // kinetic_ is that of the current velocities
};

// fix press/berendsen (end_of_step): each moved length scaled about the box centre by
//   lambda_a = [1 - dt/pdamp (P - sigma_aa) / B]^(1/3)
// with sigma from LAMMPS's default `temp` (translational KE) + the virial of this step; iso uses
// the mean diagonal stress for all three. Tilts are not changed; particles map affinely.
class BerendsenHooks : public StepHooks {
 public:
  BerendsenHooks(const StageSpec& stage, double dt) : stage_(stage), dt_(dt) {}
  void end_of_step(RunState& s) override {
    Box& box = s.snapshot.box;
    Particles& p = s.snapshot.particles;
    const KineticSums k = kinetic_sums(p, s.mass, false);
    const Eigen::Matrix3d sigma = (k.tensor + s.forces.virial) / box.volume();
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const double current = stage_.couple == Couple::iso ? sigma.trace() / 3 : sigma(a, a);
      const double arg = 1.0 - dt_ / stage_.pdamp * (stage_.pressure - current) / stage_.modulus;
      if (!(arg > 0))
        throw NumericalError(fmt::format(
            "blow-up at step {}: the Berendsen scaling 1 - dt/pdamp (P - sigma)/B = {:.6g} is not "
            "positive (sigma_{} = {:.6g}); raise pdamp or modulus",
            s.snapshot.step, arg, "xyz"[a], current));
      const double dilation = std::pow(arg, 1.0 / 3.0);
      const double old_lo = box.origin()(a), old_hi = old_lo + box.matrix()(a, a);
      const double ctr = 0.5 * (old_lo + old_hi);
      lo[a] = (old_lo - ctr) * dilation + ctr;
      hi[a] = (old_hi - ctr) * dilation + ctr;
    }
    const Box next = Box::from_lammps(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], box.xy(),
                                      box.xz(), box.yz(), "the Berendsen barostat's box");
    map_affinely(box, next, p);
    box = next;
  }

 private:
  StageSpec stage_;
  double dt_;
};

}  // namespace

std::unique_ptr<StepHooks> make_stage_hooks(const StageSpec& stage, double dt,
                                            ProtocolPosition& position, RunState& state) {
  if (stage.kind == StageKind::relax) return std::make_unique<ViscousHooks>(stage.gamma);
  if (stage.kind == StageKind::shear)
    return make_shear_hooks(stage, dt, position.shear, position.nose_hoover, position.stage_step, state);
  if (stage.kind == StageKind::pour)  // (it needs the scene and the seed: run_protocol makes it)
    throw std::logic_error("make_stage_hooks: a pour stage's hooks come from make_pour_hooks");
  if (stage.barostat == Barostat::berendsen) return std::make_unique<BerendsenHooks>(stage, dt);
  auto h = std::make_unique<NoseHooverHooks>(stage, dt, position.nose_hoover);
  h->setup(state);
  return h;
}

ThermoRow thermo_row(const RunState& s, int stage, std::int64_t step, int rattler_min_contacts) {
  ThermoRow r;
  const Particles& p = s.snapshot.particles;
  const double n = static_cast<double>(p.size());
  r.stage = stage;
  r.step = step;
  r.time = s.snapshot.time;
  KineticSums k;
  if ((s.box_rate.array() != 0.0).any()) {
    Particles lab = p;
    convert_lees_edwards_velocities(s.snapshot.box, s.box_rate, lab, true);
    k = kinetic_sums(lab, s.mass, true);
  } else {
    k = kinetic_sums(p, s.mass, true);
  }
  r.ke_trans = k.translational / n;
  r.ke_rot = k.rotational / n;
  const Eigen::Matrix3d sigma = stress_tensor(s.snapshot.box, k.tensor, s.forces.virial);
  r.stress = {sigma(0, 0), sigma(1, 1), sigma(2, 2), sigma(0, 1), sigma(0, 2), sigma(1, 2)};
  const Box& b = s.snapshot.box;
  r.volume = b.volume();
  r.phi = packing_fraction(p, b);
  // Contact numbers of the last force call; a rattler has fewer than rattler_min_contacts (one
  // pass: its contacts still count for its neighbours).
  double z_sum = 0, z_kept = 0, kept = 0;
  for (int c : s.forces.contacts) {
    z_sum += c;
    if (c >= rattler_min_contacts) {
      z_kept += c;
      kept += 1;
    }
  }
  if (!s.forces.contacts.empty()) {
    r.z_mean = z_sum / n;
    r.z_nonrattler = kept > 0 ? z_kept / kept : 0.0;
    r.rattler_fraction = 1 - kept / n;
  }
  r.box = {b.lx(), b.ly(), b.lz(), b.xy(), b.xz(), b.yz()};
  return r;
}

std::string thermo_header(bool with_strain, bool with_pour) {
  return std::string("stage,step,time,ke_trans,ke_rot,pxx,pyy,pzz,pxy,pxz,pyz,volume,phi,z_mean,z_nonrattler,"
                     "rattler_fraction,lx,ly,lz,xy,xz,yz") +
         (with_strain ? ",strain" : "") + (with_pour ? ",n_inserted,bed_height" : "");
}

std::string thermo_line(const ThermoRow& r, bool with_strain, bool with_pour) {
  std::string s = fmt::format("{},{},{:.17g},{:.17g},{:.17g}", r.stage, r.step, r.time, r.ke_trans, r.ke_rot);
  for (double v : r.stress) s += fmt::format(",{:.17g}", v);
  s += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", r.volume, r.phi, r.z_mean,
                   r.z_nonrattler, r.rattler_fraction);
  for (double v : r.box) s += fmt::format(",{:.17g}", v);
  if (with_strain) s += fmt::format(",{:.17g}", r.strain);
  if (with_pour) s += fmt::format(",{},{:.17g}", r.n_inserted, r.bed_height);
  return s;
}

namespace {

// The compress stage's stop test (as fix halt at the end of a check_every-th step): "" if not met,
// else the reason for run.log.
std::string stop_test(const StageSpec& spec, const RunState& s, const OutputSpec& out, std::int64_t step) {
  const KineticSums k = kinetic_sums(s.snapshot.particles, s.mass, true);
  double ke = k.translational / static_cast<double>(s.snapshot.particles.size());
  bool have_backbone = true;
  if (spec.ke_of == KineticMeasure::non_rattlers) {
    // No load-bearing particle (a dilute state): the rule cannot be met.
    const NonRattlerKinetic b = non_rattler_kinetic(s.snapshot.particles, s.mass, s.forces.contacts,
                                                    out.rattler_min_contacts);
    have_backbone = b.particles > 0;
    ke = have_backbone ? b.translational / static_cast<double>(b.particles) : 0.0;
  }
  const double dev = relative_stress_deviation(
      stress_tensor(s.snapshot.box, k.tensor, s.forces.virial), spec.pressure, spec.couple);
  if (!(have_backbone && ke < spec.ke_tol && dev < spec.p_tol)) return {};
  return fmt::format("converged at step {}: KE_trans/{} = {:.3e} < {:.3e}, stress deviation / P = {:.3e} < {:.3e}",
                     step, spec.ke_of == KineticMeasure::all ? "N" : "N of the non-rattlers", ke, spec.ke_tol,
                     dev, spec.p_tol);
}

// Translational kinetic energy per particle, the relax stop test's measure.
double ke_trans_per_particle(const RunState& s) {
  return kinetic_sums(s.snapshot.particles, s.mass, false).translational / static_cast<double>(s.snapshot.particles.size());
}

// A relax stage with ke_tol > 0 stops once KE_trans / N < ke_tol: "" if not (or no ke_tol).
std::string relax_stop_test(const StageSpec& spec, const RunState& s, std::int64_t step) {
  if (!(spec.ke_tol > 0)) return {};
  const double ke = ke_trans_per_particle(s);
  if (!(ke < spec.ke_tol)) return {};
  return fmt::format("kinetic energy vanished at step {}: KE_trans/N = {:.3e} < {:.3e}", step, ke, spec.ke_tol);
}

// A pour stage stops once every sphere is in and its settling energy per particle is below
// settle_ke: "" if not. The settling energy is KE_trans, except that a sphere alone on the floor
// (no pair contact, touching the floor: sim/pour.hpp) counts only its vertical
// motion, 1/2 m v_z^2: on a frictionless floor nothing damps its glide (it keeps its lateral
// velocity for ever, and KE_trans/N stalled at 1e-16 with one such sphere in a 2000-sphere bed),
// while its vertical motion is damped by the floor contact like any other.
std::string pour_stop_test(const StageSpec& spec, const RunState& s, const PourState& pour, std::int64_t step,
                           double floor_z) {
  if (pour.inserted < spec.pour_n) return {};
  const Particles& p = s.snapshot.particles;
  const std::size_t n = p.size();
  const bool have_contacts = s.forces.contacts.size() == n;
  double ke = 0;
  std::size_t gliders = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double* v = &p.velocity[3 * i];
    const bool glider = have_contacts && s.forces.contacts[i] == 0 && touches_floor(p, i, floor_z);
    gliders += glider;
    ke += 0.5 * s.mass[i] * (glider ? v[2] * v[2] : v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  ke /= static_cast<double>(n);
  if (!(ke < spec.settle_ke)) return {};
  return fmt::format("settled at step {}: all {} spheres in, KE_trans/N = {:.3e} < {:.3e}{}", step, pour.inserted, ke,
                     spec.settle_ke,
                     gliders ? fmt::format(" ({} sphere(s) alone on the floor counted by their vertical motion)", gliders)
                             : std::string());
}

}  // namespace

ProtocolResult run_protocol(const Protocol& protocol, Run& run, ProtocolPosition& pos,
                            RunObserver& observer, double max_overlap) {
  ProtocolResult result;
  RunState& s = run.state();
  const double dt = run.dt();
  const OutputSpec& out = protocol.output;
  for (; pos.stage < static_cast<int>(protocol.stages.size()); ++pos.stage) {
    const StageSpec& spec = protocol.stages[pos.stage];
    const int label = pos.stage + 1;
    const bool compress = spec.kind == StageKind::compress, shear = spec.kind == StageKind::shear;
    const bool pour = spec.kind == StageKind::pour;
    const bool dense = compress || shear || pour;  // frames, the overlap limit (relax starts from overlaps)
    const bool continued = pos.stage_started;  // restored from a checkpoint taken inside this stage
    if (!pos.stage_started) {  // (restored ones are kept)
      pos.nose_hoover = NoseHooverState{};
      pos.shear = ShearState{};
      pos.pour = PourState{};
    }
    const std::unique_ptr<StepHooks> stage_hooks =
        pour ? make_pour_hooks(spec, protocol.scene, protocol.seed, pos.pour, pos.stage_step, s)
             : make_stage_hooks(spec, dt, pos, s);
    StepHooks* hooks = stage_hooks.get();
    const std::int64_t last = spec.stage_steps();
    std::string why = compress || pour ? fmt::format("max_steps reached ({} steps) before the stop criteria", last)
                               : fmt::format("steps done ({})", last);
    // A thermo row of this stage (with the strain of a shear stage), and a frame of the state with
    // lab-frame velocities (remap v keeps them unwrapped: sim/shear.hpp).
    const auto row_at = [&](std::int64_t step, int rattler_min_contacts) {
      ThermoRow r = thermo_row(s, label, step, rattler_min_contacts);
      if (shear) r.strain = shear_strain(spec, pos.shear, step);
      if (pour) {
        r.n_inserted = pos.pour.inserted;
        r.bed_height = bed_height(s, protocol.scene.walls.z_lower);
      }
      return r;
    };
    const auto write_frame = [&](const ThermoRow& row) {
      if (!(s.box_rate.array() != 0.0).any()) return observer.snapshot(s, row);
      RunState lab = s;
      convert_lees_edwards_velocities(lab.snapshot.box, lab.box_rate, lab.snapshot.particles, true);
      observer.snapshot(lab, row);
    };
    std::size_t next_snapshot = 0;
    if (!pos.stage_started) {
      pos.stage_step = 0;
      pos.stage_start_time = s.snapshot.time;
      run.setup(hooks);
      // A compress stage must start from a state without deep overlaps (a random start's are
      // removed by a relax stage): its blow-up test would otherwise blame dt at its first step.
      if (dense && max_overlap > 0 && s.forces.max_overlap_ratio > max_overlap)
        throw InputError(fmt::format(
            "[{}] starts with an overlap of {:.3g} of the smaller radius (limit --max-overlap {}): "
            "the state is not relaxed; add a relax stage before it or lengthen it",
            spec.label, s.forces.max_overlap_ratio, max_overlap));
      pos.stage_started = true;
      const ThermoRow row = row_at(0, out.rattler_min_contacts);
      observer.thermo(row);
      // Snapshot step 0: the state entering the compress or shear stage (with stage_end_snapshots
      // after an earlier stage, that stage's end frame is already at this step: not written twice).
      if (dense && !out.snapshots.empty() && out.snapshots[0] == 0) {
        if (!(out.stage_end_snapshots && pos.stage > 0)) write_frame(row);
        ++next_snapshot;
      }
    }
    while (next_snapshot < out.snapshots.size() && out.snapshots[next_snapshot] <= pos.stage_step) ++next_snapshot;
    bool converged = false;
    bool row_written = pos.stage_step == 0;
    // The stage's stop rule at the end of every check_every-th step: sets converged and why.
    const auto test_stop = [&] {
      if (shear || pos.stage_step % spec.check_every != 0) return;  // (shear: its steps)
      const std::string reason = compress ? stop_test(spec, s, out, pos.stage_step)
                                 : pour   ? pour_stop_test(spec, s, pos.pour, pos.stage_step, protocol.scene.walls.z_lower)
                                          : relax_stop_test(spec, s, pos.stage_step);
      if (!reason.empty()) {
        converged = true;
        why = reason;
      }
    };
    if (continued && pos.stage_step > 0) {
      // The checkpoint was taken after this step's row, snapshot and stop test: a stage that had
      // converged (or reached its end) there ends here without another step.
      test_stop();
      row_written = pos.stage_step % out.thermo_every == 0 || converged || pos.stage_step == last;
    }
    while (pos.stage_step < last && !converged) {
      try {
        run.step(hooks);
      } catch (const InputError& e) {
        // The first state fitted the list (sim/run_checks.hpp); a box that no longer does has been
        // crushed by the barostat, far past any packing of these spheres.
        throw NumericalError(fmt::format(
            "[{}] blow-up at step {} of the stage: {} - the barostat crushed the box far past any packing of "
            "these spheres (phi = {:.3g}); use a lower pressure, a heavier or slower barostat (larger ptemp or "
            "pdamp, or drag), or a smaller dt",
            spec.label, pos.stage_step + 1, e.what(), row_at(pos.stage_step, 0).phi));
      }
      ++pos.stage_step;
      ++result.steps;
      s.snapshot.time = pos.stage_start_time + static_cast<double>(pos.stage_step) * dt;
      check_blow_up(s.snapshot, s.forces, dense ? max_overlap : 0.0, s.snapshot.step, dt,
                    "--max-overlap");
      row_written = false;
      if (const std::string reason = hooks->blocked(); !reason.empty()) {
        observer.thermo(row_at(pos.stage_step, out.rattler_min_contacts));
        throw StageBlocked(reason);
      }
      test_stop();
      if (pos.stage_step % out.thermo_every == 0 || converged || pos.stage_step == last) {
        const ThermoRow row = row_at(pos.stage_step, out.rattler_min_contacts);
        observer.thermo(row);
        row_written = true;
        bool frame = false;
        if (dense && next_snapshot < out.snapshots.size() && out.snapshots[next_snapshot] == pos.stage_step) {
          frame = true;
          ++next_snapshot;
        }
        // The stage's last step (before the relax stage zeroes the velocities, and before the
        // checkpoint of this step, so that a continuation counts the frame).
        if (out.stage_end_snapshots && (converged || pos.stage_step == last)) frame = true;
        if (frame) write_frame(row);
      } else if (dense && next_snapshot < out.snapshots.size() &&
                 out.snapshots[next_snapshot] == pos.stage_step) {
        write_frame(row_at(pos.stage_step, out.rattler_min_contacts));
        ++next_snapshot;
      }
      if (!observer.keep_going(s, pos)) return result;
    }
    const ThermoRow row = row_at(pos.stage_step, out.rattler_min_contacts);
    if (!row_written) observer.thermo(row);
    if (shear) why += fmt::format(", strain {:.6g}", row.strain);
    observer.stage_done(spec, row, why);
    if (shear) {  // back to lab-frame velocities; the box stands still again
      convert_lees_edwards_velocities(s.snapshot.box, s.box_rate, s.snapshot.particles, true);
      s.box_rate.setZero();
    }
    if (spec.kind == StageKind::relax && spec.zero_velocities) {
      Particles& p = s.snapshot.particles;
      std::fill(p.velocity.begin(), p.velocity.end(), 0.0);
      std::fill(p.omega.begin(), p.omega.end(), 0.0);
    }
    pos.stage_started = false;
  }
  result.completed = true;
  return result;
}

}  // namespace jampack::sim
