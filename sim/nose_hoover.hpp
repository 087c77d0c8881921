// Isobaric (NPH) box dynamics of LAMMPS `fix nph/sphere` (src/fix_nh.cpp, 2022-01-06;
// dem-model.md §3.1): Martyna-Tobias-Klein equations with Shinoda's splitting, no thermostat on
// the particles. The box strain rates eps_dot (`omega_dot`, Voigt order xx yy zz yz xz xy) obey,
// per half step dt/2,
//   eps_dot_a += dt/2 [ (sigma_aa - P) V / W_a + K_mtk / W_a ],   eps_dot_a *= f_drag   (a = x,y,z)
//   eps_dot_t += dt/2 sigma_t V / W_t,                              eps_dot_t *= f_drag   (tilts)
// with W = (N+1) ptemp pdamp^2 (the barostat mass), K_mtk = (K_xx+K_yy+K_zz) / (3N) (mtk yes),
// f_drag = 1 - dt drag / (pdamp ploop), sigma from compute temp/sphere + the pair virial, and
// couple iso/aniso/tri choosing which components move (iso: one rate from the mean diagonal
// stress; tri: tilt targets 0). Particle velocities are scaled around the first and second
// half-kicks, v_a *= exp(-dt/4 (eps_dot_a + mtk2)) twice with the triclinic coupling
// v_x -= dt/2 (v_y eps_dot_xy + v_z eps_dot_xz), v_y -= dt/2 v_z eps_dot_yz between (spins are
// not scaled); the box and the particles (affinely, through fractional coordinates) are
// remapped by half a step before and after the drift, about the box centre at the stage start.
// An optional Nose-Hoover chain of pchain thermostats (ploop sub-cycles) acts on eps_dot.
//
// One step, as FixNH::initial_integrate / final_integrate order it (the hooks of sim/run.hpp):
//   first_half(): chain; sigma(K now, W of the last force call); eps_dot half-step; v scaling
//   (the run does the first half-kick)
//   remap_half() twice: before and after the drift (remap_drift_remap: all three in one pass)
//   (the run computes forces and does the second half-kick)
//   second_half(): v scaling; sigma(K now, W now); eps_dot half-step; chain.
#pragma once
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"
#include "core/protocol.hpp"
#include "sim/kinetic.hpp"
#include "sim/verlet.hpp"

namespace jampack::sim {

// Everything the barostat carries from step to step (a checkpoint holds it).
struct NoseHooverState {
  bool started = false;                   // setup() done for this stage
  std::array<double, 6> omega{};          // integrated strains (book-keeping, as LAMMPS)
  std::array<double, 6> omega_dot{};      // strain rates, 1/time, Voigt xx yy zz yz xz xy
  std::array<double, 6> omega_mass{};     // W_a
  std::vector<double> etap, etap_dot, etap_dotdot, etap_mass;  // the chain (etap_dot: pchain + 1)
  std::array<double, 3> fixed_point{};    // the dilation centre (box centre at the stage start)
  std::array<bool, 3> scale_tilt{};       // iso/aniso: yz, xz, xy scale with their lengths
  double mtk_term2 = 0;                   // sum of diagonal rates / (3 N), from the last update
};

class NoseHooverBarostat {
 public:
  NoseHooverBarostat(const StageSpec& stage, double dt);
  // At the stage start (LAMMPS fix creation + setup): masses from ptemp, dilation centre. A
  // state restored from a checkpoint (started) is kept as it is.
  void setup(NoseHooverState& s, const Box& box, std::size_t n) const;
  // kinetic: K_ab of the current velocities and spins; virial: W of the last force call.
  void first_half(NoseHooverState& s, const Box& box, Particles& p,
                  const Eigen::Matrix3d& kinetic, const Eigen::Matrix3d& virial) const;
  // Returns K_ab after the velocity scaling: the next step's first_half needs the same (nothing
  // changes the velocities in between), so a run computes it once per step.
  Eigen::Matrix3d second_half(NoseHooverState& s, const Box& box, Particles& p,
                              const std::vector<double>& mass, const Eigen::Matrix3d& virial) const;
  // first_half, then the run's first half-kick (its time step kick_dt), in one pass over the
  // particles (the same bits as the two passes; first_half, second_half and remap_half are the
  // separate passes these fused ones are tested against).
  void first_half_and_kick(NoseHooverState& s, const Box& box, Particles& p,
                           const std::vector<double>& mass, const Eigen::Matrix3d& kinetic,
                           const Eigen::Matrix3d& virial, double kick_dt, Rotation rotation) const;
  // The run's second half-kick, then second_half, in one pass over the particles (the same bits).
  Eigen::Matrix3d kick_and_second_half(NoseHooverState& s, const Box& box, Particles& p,
                                       const std::vector<double>& mass, const Eigen::Matrix3d& virial,
                                       double kick_dt, Rotation rotation) const;
  // Half-step box change h_dot = eps_dot h (symmetric split of the tilts, exp of the lengths),
  // particles mapped affinely with it. The box afterwards is LAMMPS-legal again if a tilt went
  // beyond 0.6 of its length (a flip, as LAMMPS's pre_exchange; image flags follow).
  void remap_half(NoseHooverState& s, Box& box, Particles& p) const;
  // remap_half, the drift x += dt v, remap_half: the same bits as the three calls in turn, in
  // one pass over the particles (the step's drift under this barostat).
  void remap_drift_remap(NoseHooverState& s, Box& box, Particles& p, double dt) const;

 private:
  void omega_dot_update(NoseHooverState& s, const Box& box, const Eigen::Matrix3d& sigma,
                        double k_trace, std::size_t n) const;
  // The MTK kinetic term's sum: tr K with all three lengths moved, else K_aa of the moved ones
  // (FixNH::couple: mtk_term1 sums mvv_current[i] over p_flag[i]).
  double flagged_kinetic(const Eigen::Matrix3d& K) const {
    if (pdim_ == 3) return K.trace();
    double sum = 0;
    for (int a = 0; a < 3; ++a)
      if (flag_[a]) sum += K(a, a);
    return sum;
  }
  // v_a *= exp(-dt/4 (eps_dot_a + mtk2)), the triclinic coupling, and the same factor again.
  struct VelocityScaling {
    double f[3];
    bool tri;
    double dthalf, od3, od4, od5;
    void apply(double* v) const {
      v[0] *= f[0];
      v[1] *= f[1];
      v[2] *= f[2];
      if (tri) {  // explicit fused multiply-adds: every inlined copy rounds alike
        v[0] = std::fma(-dthalf, std::fma(v[1], od5, v[2] * od4), v[0]);
        v[1] = std::fma(-dthalf * v[2], od3, v[1]);
      }
      v[0] *= f[0];
      v[1] *= f[1];
      v[2] *= f[2];
    }
  };
  VelocityScaling velocity_scaling(const NoseHooverState& s) const;
  void scale_velocities(const NoseHooverState& s, Particles& p) const;
  void chain_update(NoseHooverState& s) const;
  // The box half a step on (s.omega advanced with it); the particles are not touched.
  Box half_step_box(NoseHooverState& s, const Box& box) const;
  StageSpec stage_;
  double dt_;
  bool flag_[6];    // which Voigt components the barostat moves
  int pdim_;        // number of moved diagonal components
  double p_freq_max_, pdrag_factor_;
};

// Maps the particles affinely from `from` into `to` (the same fractional coordinates):
// x' = o' + H' H^-1 (x - o), as LAMMPS's x2lamda / lamda2x around a box change.
void map_affinely(const Box& from, const Box& to, Particles& p);

// LAMMPS FixNH::pre_exchange: a tilt beyond 0.6 of its length is reduced by one lattice vector
// (yz first); the lattice, the particles and the unwrapped positions are unchanged (image flags
// follow). Called after every barostat step.
void flip_box_if_needed(Box& box, Particles& p);

// box -> next, the same lattice in another basis (a flip: of fix nh here, of fix deform in
// sim/shear.cpp): the image flags follow (old H n = new H n'), the positions stay.
void change_lattice_basis(Box& box, const Box& next, Particles& p);

}  // namespace jampack::sim
