#include "sim/shear.hpp"

#include <cmath>
#include <fmt/format.h>
#include <optional>

#include "core/errors.hpp"
#include "sim/kinetic.hpp"

namespace jampack::sim {

namespace {

// The box's tilt in LAMMPS h[] slot 3 (yz), 4 (xz) or 5 (xy), and a box with other tilts.
double tilt_of(const Box& b, int slot) { return slot == 3 ? b.yz() : slot == 4 ? b.xz() : b.xy(); }
double length_of(const Box& b, int axis) { return b.matrix()(axis, axis); }

Box with_tilts(const Box& b, double xy, double xz, double yz, const char* where) {
  Eigen::Matrix3d H = b.matrix();
  H(0, 1) = xy;
  H(0, 2) = xz;
  H(1, 2) = yz;
  return Box::from_matrix(b.origin(), H, where);
}

class ShearHooks : public StepHooks {
 public:
  ShearHooks(const StageSpec& stage, double dt, ShearState& shear, NoseHooverState& nh,
             const std::int64_t& done)
      : stage_(stage), dt_(dt), shear_(shear), nh_(nh), done_(done) {
    if (stage.normal == ShearNormal::pressure) barostat_.emplace(stage, dt);
  }

  void setup(RunState& s) {
    const Box& b = s.snapshot.box;
    const bool continued = shear_.started;
    if (!shear_.started) {
      // FixDeform::init: delt = (endstep - beginstep) dt; t_stop = t_start + delt rate L_grad;
      // h_rate = (t_stop - t_start) / delt.
      shear_ = ShearState{};
      shear_.started = true;
      shear_.tilt_start = tilt_of(b, stage_.tilt_slot());
      shear_.gradient_length = length_of(b, stage_.gradient_axis());
      const double delt = static_cast<double>(stage_.steps) * dt_;
      shear_.tilt_stop = shear_.tilt_start + delt * stage_.rate * shear_.gradient_length;
      shear_.h_rate = (shear_.tilt_stop - shear_.tilt_start) / delt;
    }
    if (barostat_) barostat_->setup(nh_, b, s.snapshot.particles.size());
    s.box_rate = stage_.remap == ShearRemap::v ? shear_box_rate(stage_, shear_) : Eigen::Matrix3d::Zero();
    // (a stage continued from a checkpoint holds unwrapped-frame velocities already)
    if (stage_.remap == ShearRemap::v && !continued) convert_lees_edwards_velocities(b, s.box_rate, s.snapshot.particles, false);
  }

  void first_kick(RunState& s, double dt, Rotation rotation) override {
    if (!barostat_) return StepHooks::first_kick(s, dt, rotation);
    if (!have_kinetic_) kinetic_ = kinetic_sums(s.snapshot.particles, s.mass, true).tensor;
    barostat_->first_half_and_kick(nh_, s.snapshot.box, s.snapshot.particles, s.mass, kinetic_,
                                   s.forces.virial, dt, rotation);
    have_kinetic_ = false;
  }

  void drift(RunState& s, double dt) override {
    if (barostat_) barostat_->remap_drift_remap(nh_, s.snapshot.box, s.snapshot.particles, dt);
    else StepHooks::drift(s, dt);
    // FixDeform::pre_exchange of the forced reneighbouring: the flip found at the last step.
    if (shear_.flip_due != 0) {
      Box& box = s.snapshot.box;
      const Box next = with_tilts(box, shear_.flip_xy, shear_.flip_xz, shear_.flip_yz, "the flipped box");
      change_lattice_basis(box, next, s.snapshot.particles);
      shear_.flip_due = 0;
    }
  }

  void second_kick(RunState& s, double dt, Rotation rotation) override {
    if (!barostat_) return StepHooks::second_kick(s, dt, rotation);
    kinetic_ = barostat_->kick_and_second_half(nh_, s.snapshot.box, s.snapshot.particles, s.mass,
                                               s.forces.virial, dt, rotation);
    have_kinetic_ = true;
  }

  // FixDeform::end_of_step at the step just completed (done_ + 1).
  void end_of_step(RunState& s) override {
    Box& box = s.snapshot.box;
    const int slot = stage_.tilt_slot(), flow = stage_.flow_axis();
    const std::int64_t n = done_ + 1;
    double delta = static_cast<double>(n);
    if (delta != 0.0) delta /= static_cast<double>(stage_.steps);
    double target = shear_.tilt_start + delta * (shear_.tilt_stop - shear_.tilt_start);
    // The image of the law's tilt nearest the current one (whole flow lengths).
    const double denom = length_of(box, flow);
    const double current = tilt_of(box, slot) / denom;
    while (target / denom - current > 0.0) target -= denom;
    while (target / denom - current < 0.0) target += denom;
    if (std::abs(target / denom - 1.0 - current) < std::abs(target / denom - current)) target -= denom;
    double xy = slot == 5 ? target : box.xy(), xz = slot == 4 ? target : box.xz(),
           yz = slot == 3 ? target : box.yz();
    if (stage_.flip) {
      // The flip test of every tilt on its target, yz first (which moves xz by xy).
      const double xprd = box.lx(), yprd = box.ly();
      if (std::abs(yz / yprd) > 0.5 || std::abs(xz / xprd) > 0.5 || std::abs(xy / xprd) > 0.5) {
        double fyz = yz, fxz = xz, fxy = xy;
        int flip_yz = 0, flip_xz = 0, flip_xy = 0;
        if (fyz / yprd < -0.5) { fyz += yprd; fxz += fxy; flip_yz = 1; }
        else if (fyz / yprd > 0.5) { fyz -= yprd; fxz -= fxy; flip_yz = -1; }
        if (fxz / xprd < -0.5) { fxz += xprd; flip_xz = 1; }
        if (fxz / xprd > 0.5) { fxz -= xprd; flip_xz = -1; }
        if (fxy / xprd < -0.5) { fxy += xprd; flip_xy = 1; }
        if (fxy / xprd > 0.5) { fxy -= xprd; flip_xy = -1; }
        const int own = slot == 4 ? flip_xz : slot == 5 ? flip_xy : flip_yz;
        if ((flip_xz != 0) + (flip_xy != 0) + (flip_yz != 0) > (own != 0))
          throw NumericalError(fmt::format(
              "[{}] step {}: a tilt the stage does not deform passed half its box length (xy = {:.6g}, xz = "
              "{:.6g}, yz = {:.6g}); the shear stage flips its own tilt only", stage_.label, n, xy, xz, yz));
        if (own != 0) {
          shear_.flip_due = own;
          shear_.flip_xy = fxy;
          shear_.flip_xz = fxz;
          shear_.flip_yz = fyz;
        }
      }
    }
    const Box next = with_tilts(box, xy, xz, yz, "the sheared box");
    if (stage_.remap == ShearRemap::x) map_affinely(box, next, s.snapshot.particles);
    box = next;
  }

 private:
  StageSpec stage_;
  double dt_;
  ShearState& shear_;
  NoseHooverState& nh_;
  const std::int64_t& done_;
  std::optional<NoseHooverBarostat> barostat_;
  Eigen::Matrix3d kinetic_ = Eigen::Matrix3d::Zero();
  bool have_kinetic_ = false;
};

}  // namespace

double shear_strain(const StageSpec& stage, const ShearState& s, std::int64_t n) {
  if (!s.started || stage.steps == 0) return 0.0;
  double delta = static_cast<double>(n);
  if (delta != 0.0) delta /= static_cast<double>(stage.steps);
  return delta * (s.tilt_stop - s.tilt_start) / s.gradient_length;
}

void convert_lees_edwards_velocities(const Box& box, const Eigen::Matrix3d& box_rate, Particles& p,
                                     bool to_lab) {
  // H_dot has one non-zero column (the gradient axis g): H_dot floor(s) = H_dot(:, g) floor(s_g).
  int g = -1;
  for (int c = 0; c < 3; ++c)
    if ((box_rate.col(c).array() != 0.0).any()) g = c;
  if (g < 0) return;
  const Eigen::Vector3d column = box_rate.col(g) * (to_lab ? -1.0 : 1.0);
  const Eigen::RowVector3d to_s = box.inverse().row(g);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d x(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
    const double k = std::floor(to_s.dot(x - box.origin()));
    if (k == 0) continue;
    for (int c = 0; c < 3; ++c) p.velocity[3 * i + c] += k * column(c);
  }
}

Eigen::Matrix3d shear_box_rate(const StageSpec& stage, const ShearState& s) {
  Eigen::Matrix3d rate = Eigen::Matrix3d::Zero();
  rate(stage.flow_axis(), stage.gradient_axis()) = s.h_rate;
  return rate;
}

std::unique_ptr<StepHooks> make_shear_hooks(const StageSpec& stage, double dt, ShearState& shear,
                                            NoseHooverState& barostat, const std::int64_t& step,
                                            RunState& state) {
  auto h = std::make_unique<ShearHooks>(stage, dt, shear, barostat, step);
  h->setup(state);
  return h;
}

}  // namespace jampack::sim
