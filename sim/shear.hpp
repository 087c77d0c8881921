// The shear stage of `jampack run`: LAMMPS `fix deform N PLANE erate RATE remap x|v flip yes|no`
// (src/fix_deform.cpp, stable_29Sep2021; docs/notes/lammps_fix_deform.md), alone at constant
// volume or beside `fix nph/sphere y|z` (normal = "pressure": sim/nose_hoover.hpp on the gradient
// length only, tilts not scaled).
//
// The tilt law (FixDeform::init / end_of_step). For the tilt t of plane xy (t = xy, gradient y,
// flow x), xz (t = xz, gradient z, flow x) or yz (t = yz, gradient z, flow y), over a stage of
// S steps from step 0:
//   delt = S dt,  t_stop = t_start + delt rate L_grad(0)  (engineering: the length at the start),
//   t(n) = t_start + (n / S) (t_stop - t_start), then moved by whole flow lengths L_flow to the
//   image nearest the current tilt (so the law continues across flips),
// set at the end of every step n (after the second half-kick); the forces of step n + 1 see t(n).
// The box velocity is h_rate = (t_stop - t_start) / delt, constant over the stage even when a
// barostat changes L_grad.
//
// remap x: every particle is mapped affinely with the box at each change (x -> lambda before,
// lambda -> x after); velocities are not touched, so the affine motion never enters the springs or
// the damping (LAMMPS: only v_i - v_j does).
// remap v (Lees-Edwards): positions are not mapped; a pair joined through an image across the
// gradient boundary sees that image move with the box: for r_ij = x_i - x_j + H n the image of j
// moves at v_j - H_dot n, so v_ij = v_i - v_j + H_dot n (both kernels: SceneForces::set_box_rate).
// jampack keeps positions unwrapped, so a sphere's velocity stays continuous where LAMMPS, on
// wrapping it at a reneighbouring, shifts it by -/+ h_rate; thermo's kinetic terms take the
// velocity of each sphere's image in the primary cell, v - H_dot floor(s) (s its fractional
// coordinates), which is LAMMPS's wherever LAMMPS has wrapped the sphere. (The barostat of normal =
// "pressure" sees the unwrapped velocities: its K_zz, K_yy are the same, trace K differs by the
// streaming of crossed spheres, ~ (rate L)^2 of a few; LAMMPS's flip at remap v also wraps
// spheres without the velocity shift, a defect of that version jampack does not copy.)
//
// flip: once |t(n)| > L_flow / 2 (strict, no margin, as FixDeform) the flip is due: the box of
// step n is the unflipped one, and at step n + 1, after the drift and before the forces (LAMMPS:
// pre_exchange of a forced reneighbouring), the tilt becomes t(n) -/+ L_flow: the same lattice,
// image flags changed with it, the unwrapped positions and every spring unchanged.
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <memory>

#include "core/protocol.hpp"
#include "sim/nose_hoover.hpp"
#include "sim/run.hpp"

namespace jampack::sim {

// What the shear stage carries from step to step (a checkpoint holds it).
struct ShearState {
  bool started = false;
  double tilt_start = 0, tilt_stop = 0;  // the law's end points (length)
  double gradient_length = 0;            // L_grad at the stage start
  double h_rate = 0;                     // d(tilt)/dt, length/time
  int flip_due = 0;                      // 0, or the LAMMPS flip direction (+1: tilt += L_flow)
  double flip_xy = 0, flip_xz = 0, flip_yz = 0;  // the tilts after the due flip (a yz flip moves xz by xy)
};

// The strain reached at stage step n: (t(n) - t_start) / L_grad(0), before any flip's shift.
double shear_strain(const StageSpec& stage, const ShearState& s, std::int64_t n);

// The box velocity H_dot of a shear stage (zero but for the tilt's entry), for the kernels under
// remap v and for thermo's lab-frame velocities.
Eigen::Matrix3d shear_box_rate(const StageSpec& stage, const ShearState& s);

// Converts the velocities between the lab frame (each sphere's image in the primary cell, as LAMMPS
// keeps it) and jampack's unwrapped frame under remap v: v_unwrapped = v_lab + H_dot floor(s),
// s = H^-1 (x - origin) the fractional coordinates of the unwrapped position (to_lab: the inverse).
// At a shear stage's start (lab -> unwrapped) and end, and for thermo and snapshots in between.
void convert_lees_edwards_velocities(const Box& box, const Eigen::Matrix3d& box_rate, Particles& p,
                                     bool to_lab);

// The hooks of a shear stage: fix deform at the end of each step and its flip after the drift;
// with normal = "pressure", fix nph/sphere on the gradient length around it. `step` is the stage's
// step counter, read at end_of_step (the step just completed).
std::unique_ptr<StepHooks> make_shear_hooks(const StageSpec& stage, double dt, ShearState& shear,
                                            NoseHooverState& barostat, const std::int64_t& step,
                                            RunState& state);

}  // namespace jampack::sim
