#include "sim/nose_hoover.hpp"

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"
#include "sim/parallel_pass.hpp"
#include <fmt/format.h>

namespace jampack::sim {

// Voigt slots: 0 xx, 1 yy, 2 zz, 3 yz, 4 xz, 5 xy (LAMMPS h[] and omega_dot[] order).
NoseHooverBarostat::NoseHooverBarostat(const StageSpec& stage, double dt) : stage_(stage), dt_(dt) {
  for (int a = 0; a < 6; ++a) flag_[a] = a < 3 || stage.couple == Couple::tri;
  pdim_ = 3;
  if (stage.kind == StageKind::shear) {
    // The normal stress of a shear stage: the gradient length alone (fix nph/sphere y|z beside fix
    // deform); the other lengths and every tilt are not the barostat's.
    for (int a = 0; a < 6; ++a) flag_[a] = a == stage.gradient_axis();
    pdim_ = 1;
  }
  // Every moved component has the period pdamp: p_freq = 1 / pdamp for all of them.
  p_freq_max_ = 1 / stage.pdamp;
  pdrag_factor_ = 1 - dt * p_freq_max_ * stage.drag / stage.ploop;
}

void NoseHooverBarostat::setup(NoseHooverState& s, const Box& box, std::size_t n) const {
  if (s.started) return;
  s = NoseHooverState{};
  s.started = true;
  const double kt = stage_.ptemp;  // k_B = 1 in reduced units
  const double nkt = (static_cast<double>(n) + 1) * kt;
  const double p_freq = 1 / stage_.pdamp;
  for (int a = 0; a < 6; ++a)
    if (flag_[a]) s.omega_mass[a] = nkt / (p_freq * p_freq);
  for (int a = 0; a < 3; ++a) s.fixed_point[a] = box.origin()(a) + 0.5 * box.matrix()(a, a);
  // Tilts of a box that only dilates (iso, aniso) scale with their lengths, as LAMMPS's
  // scalexy/xz/yz defaults (on where the tilt is nonzero).
  s.scale_tilt = {false, false, false};
  if (stage_.couple != Couple::tri && stage_.kind != StageKind::shear)
    s.scale_tilt = {box.yz() != 0, box.xz() != 0, box.xy() != 0};  // (shear: fix deform owns them)
  const int m = stage_.pchain;
  if (m > 0) {
    s.etap.assign(m, 0.0);
    s.etap_dot.assign(m + 1, 0.0);
    s.etap_dotdot.assign(m, 0.0);
    s.etap_mass.assign(m, kt / (p_freq_max_ * p_freq_max_));
    for (int ich = 1; ich < m; ++ich)
      s.etap_dotdot[ich] =
          (s.etap_mass[ich - 1] * s.etap_dot[ich - 1] * s.etap_dot[ich - 1] - kt) / s.etap_mass[ich];
  }
}

// f_omega = (sigma_aa - P) V / W_a + K_mtk / W_a for the lengths, sigma_t V / W_t for the tilts
// (target 0); each rate then multiplied by the drag factor. k_trace = the sum of K_aa over the
// moved lengths (flagged_kinetic; K_xx + K_yy + K_zz for iso, aniso, tri), as FixNH's mtk_term1.
void NoseHooverBarostat::omega_dot_update(NoseHooverState& s, const Box& box,
                                          const Eigen::Matrix3d& sigma, double k_trace,
                                          std::size_t n) const {
  const double volume = box.volume();
  double p_current[6];
  if (stage_.couple == Couple::iso) {
    p_current[0] = p_current[1] = p_current[2] = sigma.trace() / 3;
  } else {
    for (int a = 0; a < 3; ++a) p_current[a] = sigma(a, a);
  }
  p_current[3] = sigma(1, 2);
  p_current[4] = sigma(0, 2);
  p_current[5] = sigma(0, 1);
  for (int a = 0; a < 6; ++a)
    if (flag_[a] && !std::isfinite(p_current[a]))
      throw NumericalError("non-finite stress in the barostat: the run has blown up (reduce dt)");
  const double p_hydro = stage_.pressure;
  const double N = static_cast<double>(n);
  const double mtk_term1 = stage_.mtk ? k_trace / (pdim_ * N) : 0.0;
  const double dthalf = 0.5 * dt_;
  for (int a = 0; a < 3; ++a) {
    if (!flag_[a]) continue;
    const double f = (p_current[a] - p_hydro) * volume / s.omega_mass[a] + mtk_term1 / s.omega_mass[a];
    s.omega_dot[a] += f * dthalf;
    s.omega_dot[a] *= pdrag_factor_;
  }
  s.mtk_term2 = 0;
  if (stage_.mtk) s.mtk_term2 = (s.omega_dot[0] + s.omega_dot[1] + s.omega_dot[2]) / (pdim_ * N);
  for (int a = 3; a < 6; ++a)
    if (flag_[a]) {
      const double f = p_current[a] * volume / s.omega_mass[a];
      s.omega_dot[a] += f * dthalf;
      s.omega_dot[a] *= pdrag_factor_;
    }
}

NoseHooverBarostat::VelocityScaling NoseHooverBarostat::velocity_scaling(const NoseHooverState& s) const {
  const double dt4 = 0.25 * dt_;
  VelocityScaling f;
  for (int a = 0; a < 3; ++a) f.f[a] = std::exp(-dt4 * (s.omega_dot[a] + s.mtk_term2));
  f.tri = stage_.couple == Couple::tri;
  f.dthalf = 0.5 * dt_;
  f.od3 = s.omega_dot[3];
  f.od4 = s.omega_dot[4];
  f.od5 = s.omega_dot[5];
  return f;
}

void NoseHooverBarostat::scale_velocities(const NoseHooverState& s, Particles& p) const {
  const VelocityScaling f = velocity_scaling(s);
  const long n = static_cast<long>(p.size());
  double* v = p.velocity.data();
  parallel_for(n, particle_pass_team(n), [&](long i) { f.apply(v + 3 * i); });
}

// The barostat's thermostat chain (FixNH::nhc_press_integrate), ploop sub-cycles.
void NoseHooverBarostat::chain_update(NoseHooverState& s) const {
  const int m = stage_.pchain;
  if (m == 0) return;
  const double kt = stage_.ptemp, dt4 = 0.25 * dt_, dt8 = 0.125 * dt_, dthalf = 0.5 * dt_;
  const bool iso = stage_.couple == Couple::iso;
  auto ke_box = [&] {
    double ke = 0;
    for (int a = 0; a < 6; ++a)
      if (flag_[a]) ke += s.omega_mass[a] * s.omega_dot[a] * s.omega_dot[a];
    return ke;
  };
  int pdof = 0;
  for (int a = 0; a < 6; ++a) pdof += flag_[a];
  const double lkt_press = iso ? kt : pdof * kt;
  s.etap_dotdot[0] = (ke_box() - lkt_press) / s.etap_mass[0];
  const double ncfac = 1.0 / stage_.ploop;
  for (int loop = 0; loop < stage_.ploop; ++loop) {
    for (int ich = m - 1; ich > 0; --ich) {
      const double e = std::exp(-ncfac * dt8 * s.etap_dot[ich + 1]);
      s.etap_dot[ich] *= e;
      s.etap_dot[ich] += s.etap_dotdot[ich] * ncfac * dt4;
      s.etap_dot[ich] *= pdrag_factor_;
      s.etap_dot[ich] *= e;
    }
    double e = std::exp(-ncfac * dt8 * s.etap_dot[1]);
    s.etap_dot[0] *= e;
    s.etap_dot[0] += s.etap_dotdot[0] * ncfac * dt4;
    s.etap_dot[0] *= pdrag_factor_;
    s.etap_dot[0] *= e;
    for (int ich = 0; ich < m; ++ich) s.etap[ich] += ncfac * dthalf * s.etap_dot[ich];
    const double factor = std::exp(-ncfac * dthalf * s.etap_dot[0]);
    for (int a = 0; a < 6; ++a)
      if (flag_[a]) s.omega_dot[a] *= factor;
    s.etap_dotdot[0] = (ke_box() - lkt_press) / s.etap_mass[0];
    s.etap_dot[0] *= e;
    s.etap_dot[0] += s.etap_dotdot[0] * ncfac * dt4;
    s.etap_dot[0] *= e;
    for (int ich = 1; ich < m; ++ich) {
      e = std::exp(-ncfac * dt8 * s.etap_dot[ich + 1]);
      s.etap_dot[ich] *= e;
      s.etap_dotdot[ich] =
          (s.etap_mass[ich - 1] * s.etap_dot[ich - 1] * s.etap_dot[ich - 1] - kt) / s.etap_mass[ich];
      s.etap_dot[ich] += s.etap_dotdot[ich] * ncfac * dt4;
      s.etap_dot[ich] *= e;
    }
  }
}

void NoseHooverBarostat::first_half(NoseHooverState& s, const Box& box, Particles& p,
                                    const Eigen::Matrix3d& kinetic,
                                    const Eigen::Matrix3d& virial) const {
  chain_update(s);
  omega_dot_update(s, box, (kinetic + virial) / box.volume(), flagged_kinetic(kinetic), p.size());
  scale_velocities(s, p);
}

void NoseHooverBarostat::first_half_and_kick(NoseHooverState& s, const Box& box, Particles& p,
                                             const std::vector<double>& mass,
                                             const Eigen::Matrix3d& kinetic,
                                             const Eigen::Matrix3d& virial, double kick_dt,
                                             Rotation rotation) const {
  chain_update(s);
  omega_dot_update(s, box, (kinetic + virial) / box.volume(), flagged_kinetic(kinetic), p.size());
  const VelocityScaling f = velocity_scaling(s);
  const long n = static_cast<long>(p.size());
  double* v = p.velocity.data();
  if (rotation == Rotation::on) {
    parallel_for(n, particle_pass_team(n), [&](long i) {
      f.apply(v + 3 * i);
      half_kick_particle<Rotation::on>(p, mass, kick_dt, i);
    });
  } else {
    parallel_for(n, particle_pass_team(n), [&](long i) {
      f.apply(v + 3 * i);
      half_kick_particle<Rotation::off>(p, mass, kick_dt, i);
    });
  }
}

Eigen::Matrix3d NoseHooverBarostat::kick_and_second_half(NoseHooverState& s, const Box& box,
                                                         Particles& p,
                                                         const std::vector<double>& mass,
                                                         const Eigen::Matrix3d& virial,
                                                         double kick_dt, Rotation rotation) const {
  const VelocityScaling f = velocity_scaling(s);
  double* v = p.velocity.data();
  const KineticSums k =
      rotation == Rotation::on
          ? kinetic_sums_after(p, mass, true, [&](long i) {
              half_kick_particle<Rotation::on>(p, mass, kick_dt, i);
              f.apply(v + 3 * i);
            })
          : kinetic_sums_after(p, mass, true, [&](long i) {
              half_kick_particle<Rotation::off>(p, mass, kick_dt, i);
              f.apply(v + 3 * i);
            });
  omega_dot_update(s, box, (k.tensor + virial) / box.volume(), flagged_kinetic(k.tensor), p.size());
  chain_update(s);
  return k.tensor;
}

Eigen::Matrix3d NoseHooverBarostat::second_half(NoseHooverState& s, const Box& box, Particles& p,
                                                const std::vector<double>& mass,
                                                const Eigen::Matrix3d& virial) const {
  scale_velocities(s, p);
  const KineticSums k = kinetic_sums(p, mass, true);
  omega_dot_update(s, box, (k.tensor + virial) / box.volume(), flagged_kinetic(k.tensor), p.size());
  chain_update(s);
  return k.tensor;
}

Box NoseHooverBarostat::half_step_box(NoseHooverState& s, const Box& box) const {
  const double dto = 0.5 * dt_;
  for (int a = 0; a < 6; ++a) s.omega[a] += dto * s.omega_dot[a];
  const double* od = s.omega_dot.data();
  // h = [lx, ly, lz, yz, xz, xy]; the lengths stay at their old values until the end (LAMMPS
  // recomputes h[0..2] from the bounds only in set_global_box, after both tilt passes).
  double h[6] = {box.lx(), box.ly(), box.lz(), box.yz(), box.xz(), box.xy()};
  const double dto2 = dto / 2, dto4 = dto / 4, dto8 = dto / 8;
  const bool tri = stage_.couple == Couple::tri;
  auto tilt_pass = [&] {
    double e = std::exp(dto8 * od[0]);
    h[4] *= e;
    h[4] += dto4 * (od[5] * h[3] + od[4] * h[2]);
    h[4] *= e;
    e = std::exp(dto4 * od[1]);
    h[3] *= e;
    h[3] += dto2 * (od[3] * h[2]);
    h[3] *= e;
    e = std::exp(dto4 * od[0]);
    h[5] *= e;
    h[5] += dto2 * (od[5] * h[1]);
    h[5] *= e;
    e = std::exp(dto8 * od[0]);
    h[4] *= e;
    h[4] += dto4 * (od[5] * h[3] + od[4] * h[2]);
    h[4] *= e;
  };
  if (tri) tilt_pass();
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    if (!flag_[a]) continue;  // (LAMMPS remaps the moved lengths only: set below as they were)
    const double e = std::exp(dto * od[a]);
    lo[a] = (box.origin()(a) - s.fixed_point[a]) * e + s.fixed_point[a];
    hi[a] = (box.origin()(a) + box.matrix()(a, a) - s.fixed_point[a]) * e + s.fixed_point[a];
    if (a == 1 && s.scale_tilt[2]) h[5] *= e;
    if (a == 2 && s.scale_tilt[1]) h[4] *= e;
    if (a == 2 && s.scale_tilt[0]) h[3] *= e;
  }
  if (tri) tilt_pass();
  Eigen::Vector3d origin = box.origin();
  Eigen::Matrix3d H = box.matrix();
  H(0, 1) = h[5];
  H(0, 2) = h[4];
  H(1, 2) = h[3];
  for (int a = 0; a < 3; ++a) {
    if (!flag_[a]) continue;
    origin(a) = lo[a];
    H(a, a) = hi[a] - lo[a];
    if (!(hi[a] - lo[a] > 0) || !std::isfinite(hi[a] - lo[a]))
      throw NumericalError(fmt::format(
          "the barostat's box collapsed: its length l{} became {:.6g} (strain rate {:.6g} per time): the "
          "compression outran what the contacts can resist; this is a blow-up of the barostat, not of the "
          "input: use a lower pressure, a heavier or slower barostat (larger ptemp or pdamp, or drag), or a "
          "smaller dt",
          "xyz"[a], hi[a] - lo[a], od[a]));
  }
  if (!std::isfinite(h[3]) || !std::isfinite(h[4]) || !std::isfinite(h[5]))
    throw NumericalError("the barostat's box tilts became non-finite: the run has blown up (reduce dt)");
  return Box::from_matrix(origin, H, "the barostat's box");
}

void NoseHooverBarostat::remap_half(NoseHooverState& s, Box& box, Particles& p) const {
  const Box next = half_step_box(s, box);
  map_affinely(box, next, p);
  box = next;
}

namespace {

// y = o' + M (x - o) of one particle, M = H' H^-1 row-major: the arithmetic of map_affinely, in
// one place so that the fused drift rounds as the separate passes do.
struct AffineMap {
  double m[9], from[3], to[3];
  AffineMap(const Box& a, const Box& b) {
    const Eigen::Matrix3d M = b.matrix() * a.inverse();
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) m[3 * r + k] = M(r, k);
      from[r] = a.origin()(r);
      to[r] = b.origin()(r);
    }
  }
  void apply(const double* x, double* y) const {
    const double d0 = x[0] - from[0], d1 = x[1] - from[1], d2 = x[2] - from[2];
    const double y0 = to[0] + (m[0] * d0 + m[1] * d1 + m[2] * d2);
    const double y1 = to[1] + (m[3] * d0 + m[4] * d1 + m[5] * d2);
    const double y2 = to[2] + (m[6] * d0 + m[7] * d1 + m[8] * d2);
    y[0] = y0;
    y[1] = y1;
    y[2] = y2;
  }
};

}  // namespace

void NoseHooverBarostat::remap_drift_remap(NoseHooverState& s, Box& box, Particles& p,
                                           double dt) const {
  // The two boxes depend on eps_dot and the box only, so both are known before the particles
  // move; each particle then takes the three updates in turn, as the three passes would.
  const Box mid = half_step_box(s, box);
  const Box next = half_step_box(s, mid);
  const AffineMap first(box, mid), second(mid, next);
  const long n = static_cast<long>(p.size());
  double* x = p.position.data();
  const double* v = p.velocity.data();
  parallel_for_simd(n, particle_pass_team(n), [&](long i) {
    double y[3];
    first.apply(x + 3 * i, y);                                 // remap_half
    for (int c = 0; c < 3; ++c) y[c] += dt * v[3 * i + c];     // drift
    second.apply(y, x + 3 * i);                                // remap_half
  });
  box = next;
}

void map_affinely(const Box& from, const Box& to, Particles& p) {
  const AffineMap map(from, to);
  const long n = static_cast<long>(p.size());
  double* x = p.position.data();
  parallel_for_simd(n, particle_pass_team(n), [&](long i) { map.apply(x + 3 * i, x + 3 * i); });
}

void flip_box_if_needed(Box& box, Particles& p) {
  // LAMMPS FixNH::pre_exchange: a tilt beyond (1/2 + 0.1) of its length is reduced by one
  // lattice vector (yz first, which also moves xz by xy). The lattice is the same; image flags
  // change with it so that unwrapped positions stay where they are.
  double xy = box.xy(), xz = box.xz(), yz = box.yz();
  const double xmax = 0.6 * box.lx(), ymax = 0.6 * box.ly();
  int flip_yz = 0, flip_xz = 0, flip_xy = 0;
  if (yz < -ymax) { yz += box.ly(); xz += xy; flip_yz = 1; }
  else if (yz >= ymax) { yz -= box.ly(); xz -= xy; flip_yz = -1; }
  if (xz < -xmax) { xz += box.lx(); flip_xz = 1; }
  else if (xz >= xmax) { xz -= box.lx(); flip_xz = -1; }
  if (xy < -xmax) { xy += box.lx(); flip_xy = 1; }
  else if (xy >= xmax) { xy -= box.lx(); flip_xy = -1; }
  if (!flip_yz && !flip_xz && !flip_xy) return;
  change_lattice_basis(box, Box::from_lammps(box.xlo(), box.xhi(), box.ylo(), box.yhi(), box.zlo(),
                                             box.zhi(), xy, xz, yz, "the flipped box"), p);
}

void change_lattice_basis(Box& box, const Box& next, Particles& p) {
  if (p.has_image()) {
    // old H n = new H n'  =>  n' = H_new^-1 H_old n, an integer matrix.
    const Eigen::Matrix3d M = (next.inverse() * box.matrix()).array().round().matrix();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector3d n(p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]);
      const Eigen::Vector3d m = M * n;
      for (int c = 0; c < 3; ++c) p.image[3 * i + c] = static_cast<int>(m(c));
    }
  }
  box = next;
}

}  // namespace jampack::sim
