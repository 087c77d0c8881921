// The granular pair law of the fast kernel over a batch of touching contacts, written for the
// vectoriser: one `#pragma omp simd` loop, every branch of the law a select, so that the
// compiler evaluates 4 or 8 contacts per instruction (AVX2 / AVX-512) and the square roots and
// divisions of different contacts overlap instead of forming one long dependent chain per
// contact (where a scalar law spends its time).
//
// The law is that of reference/contact_law.hpp (LAMMPS pair_style granular 2022-01-06,
// dem-model.md §1), term by term; units as there (forces in force units, springs xi in length,
// the twist angle in radians). fast/contacts.cpp finds the touching entries of a slab of its list
// (ContactBatch), calls contact_law_batch, and adds the per-contact forces and torques to the
// particles in list order (deterministic for any thread count and vector width).
//
// A select evaluates both sides, so masked-off lanes may hold Inf or NaN (0/0 for a zero spring)
// that are never selected; the damping model is a loop-invariant choice among coefficients (zeros
// add exactly). Where reference/contact_law.hpp divides, this law multiplies by one reciprocal
// (n = r_ij / r, R_eff and m_eff, the spring resets by 1/k, the frame correction's length ratio as
// one root): results within a few ulp of the reference's, far inside the gate's 1e-12. r itself is
// the same sqrt(r^2), so the overlap delta = R_i + R_j - r (which cancels) is bit for bit the
// reference's.
//
// GCC 12 vectorises this loop only with -fno-trapping-math (CMakeLists.txt), and it is built with
// GCC's emulated gathers, which were faster than hardware gathers where measured (BENCHMARKS.md).
// The loop is bound by its ~25 gathered values and its roots and divisions, not by branches.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/contact_params.hpp"

namespace jampack::fast {

// A chunk of touching entries of one slab of the list, structure of arrays of a fixed capacity:
// list index q, particles i (smaller id) and j, r_ij = x_i - x_j + H n and its squared length (as
// the touching test computed it); then the law's output per contact: the force on i (j gets minus
// it), the two torques and the springs after this step. The arrays live inside the struct, so that
// every one of them is addressed from the batch's one base pointer with a constant offset: the
// finder's loop, which fills seven of them per list entry, then needs no register per array.
struct ContactBatch {
  // Contacts per chunk: a multiple of the law loop's vector width (so that a contact's lane, and
  // with it the rounding of its last bits, does not depend on where the chunk boundaries fall) and
  // small enough that the whole batch (44 kB) stays in L1/L2 between the three passes.
  static constexpr std::size_t capacity = 256;
  alignas(64) std::uint32_t q[capacity], i[capacity], j[capacity];
  alignas(64) double rx[capacity], ry[capacity], rz[capacity], r2[capacity];
  alignas(64) double fx[capacity], fy[capacity], fz[capacity];
  alignas(64) double ti_x[capacity], ti_y[capacity], ti_z[capacity];
  alignas(64) double tj_x[capacity], tj_y[capacity], tj_z[capacity];
  // The springs after this step, per contact, for the caller to store at entry q (a scatter
  // from the loop does not vectorise with GCC 12 at 256 bits): sliding, rolling, twist (written
  // only for the enabled slots).
  alignas(64) double xi_x[capacity], xi_y[capacity], xi_z[capacity];
  alignas(64) double roll_x[capacity], roll_y[capacity], roll_z[capacity];
  alignas(64) double twist[capacity];
  // Sheared only: the velocity H_dot n of the image of j (Lees-Edwards), added to v_i - v_j.
  alignas(64) double dvx[capacity], dvy[capacity], dvz[capacity];
  std::size_t n = 0;  // contacts in the batch; the finder writes slot n unconditionally and
                      // advances n only for a touching entry (no unpredictable branch per entry)
  std::size_t size() const { return n; }
};

// Per-particle inputs (SoA as in core/particles.hpp: x,y,z interleaved per particle) and the
// history arrays of the list (3 per entry for the springs, 1 for the twist; null when the slot is
// disabled).
struct LawInputs {
  const double* velocity;
  const double* omega;
  const double* radius;
  const double* mass;
  const double* xi;
  const double* xi_roll;
  const double* xi_twist;
};

// One history spring of the linear law, sliding (k_t, gamma = eta_t, v = v_tr) or rolling
// (k_roll, gamma_roll, v = v_roll), in select form so that the batch loop stays vectorised (the
// branchy twin is reference/contact_law.hpp, whose rotate_into_tangent_plane does the same):
//   frame correction (Luding eq. 17): xi projected into the tangent plane and rescaled to its
//     length, where the normal part matters (u |xi.n| k > 1e-10 F_crit);
//   increment xi += v dt_u (dt_u = u dt: 0 without update_history);
//   force F = -k xi - gamma v, capped at F_crit (a zero spring gives no capped force);
//   reset (Luding eq. 20): where u |F| > F_crit, xi = -(F_capped + gamma v) / k.
// Units: xi length, v length/time, k force/length, F force. xi is updated in place.
inline void advance_spring(double& ex, double& ey, double& ez, double nx, double ny, double nz,
                           double vx, double vy, double vz, double k, double inv_k, double gamma,
                           double F_crit, double u, double dt_u, double& Fx, double& Fy,
                           double& Fz) {
  const double along = ex * nx + ey * ny + ez * nz;
  const double px = ex - along * nx, py = ey - along * ny, pz = ez - along * nz;
  // |xi| / |xi_projected| as one root of the squared ratio.
  const double projected2 = px * px + py * py + pz * pz;
  const double ratio = std::sqrt((ex * ex + ey * ey + ez * ez) / projected2);
  const double scale = projected2 > 0 ? ratio : 0.0;
  const bool rotate = u * std::abs(along) * k > 1e-10 * F_crit;
  ex = rotate ? px * scale : ex;
  ey = rotate ? py * scale : ey;
  ez = rotate ? pz * scale : ez;
  ex += vx * dt_u;
  ey += vy * dt_u;
  ez += vz * dt_u;
  Fx = -k * ex - gamma * vx;
  Fy = -k * ey - gamma * vy;
  Fz = -k * ez - gamma * vz;
  const double F_mag = std::sqrt(Fx * Fx + Fy * Fy + Fz * Fz);
  const bool slip = F_mag > F_crit;
  const bool spring = ex * ex + ey * ey + ez * ez != 0;
  const double capped = F_crit / F_mag;
  const double cap = slip ? (spring ? capped : 0.0) : 1.0;
  Fx *= cap;
  Fy *= cap;
  Fz *= cap;
  const bool reset = u * F_mag > F_crit && spring;
  const double sx = -(Fx + gamma * vx) * inv_k, sy = -(Fy + gamma * vy) * inv_k,
               sz = -(Fz + gamma * vz) * inv_k;
  ex = reset ? sx : ex;
  ey = reset ? sy : ey;
  ez = reset ? sz : ez;
}

// The law's loop invariants for one call: the interaction's constants as plain numbers (held as
// a local, so that the stores of the batch loop cannot alias them) and the runtime switches as
// numbers, not booleans (GCC 12 cannot vectorise a select on a loop-invariant bool).
struct LawConstants {
  double kn, kt, xgamma_t, mu_s, k_roll, gamma_roll, mu_roll, k_twist, gamma_twist, mu_twist;
  double inv_kt, inv_k_roll;  // 1/k (inf, unused, when k = 0)
  // u = 1 with update_history, 0 without: the springs advance by v dt_u and rotate or reset only
  // where u |x| exceeds a threshold >= 0; u_twist: sds twisting resets only with k_twist > 0.
  double u, dt_u, u_twist;
  double F_n_floor;  // limit_damping: F_n >= 0; else -inf
  // eta_n = c_velocity + c_mass m_eff + c_visco m_eff root + c_restitution root, root =
  // sqrt(c_ra R_eff delta + c_km kn m_eff): exactly one coefficient is non-zero (dem-model.md
  // §1.2), and zeros add exactly.
  double c_velocity, c_mass, c_visco, c_restitution, c_ra, c_km;
};

inline LawConstants law_constants(const InteractionParams& law, double dt, bool update_history) {
  LawConstants c{};
  c.kn = law.kn, c.kt = law.kt, c.xgamma_t = law.xgamma_t, c.mu_s = law.mu_s;
  c.k_roll = law.k_roll, c.gamma_roll = law.gamma_roll, c.mu_roll = law.mu_roll;
  c.k_twist = law.k_twist, c.gamma_twist = law.gamma_twist, c.mu_twist = law.mu_twist;
  c.inv_kt = 1.0 / law.kt, c.inv_k_roll = 1.0 / law.k_roll;
  c.u = update_history ? 1.0 : 0.0, c.dt_u = c.u * dt;
  c.u_twist = law.twisting == Twisting::sds && !(law.k_twist > 0) ? 0.0 : c.u;
  c.F_n_floor = law.limit_damping ? 0.0 : -INFINITY;
  switch (law.damping) {
    case Damping::velocity: c.c_velocity = law.gamma_n; break;
    case Damping::mass_velocity: c.c_mass = law.gamma_n; break;
    case Damping::viscoelastic: c.c_visco = law.gamma_n; break;
    case Damping::coeff_restitution: {
      const double l = std::log(law.restitution);
      c.c_restitution = 2 * (-l / std::sqrt(M_PI * M_PI + l * l));
      break;
    }
  }
  c.c_ra = law.damping == Damping::viscoelastic ? 1.0 : 0.0;
  c.c_km = law.damping == Damping::coeff_restitution ? 1.0 : 0.0;
  return c;
}

// One contact as the law sees it, from body i: the unit normal n (from j to i), the overlap
// delta (length), R_eff and m_eff, the levers of the sliding torque on i and j, the relative
// velocity v = v_i - v_j, s = R_i w_i + R_j w_j (the contact point slips at v_tr = v_t - s x n)
// and dw = w_i - w_j (rolling and twisting).
//   two spheres: R_eff = R_i R_j / (R_i + R_j), m_eff = m_i m_j / (m_i + m_j), levers R - delta/2;
//   a sphere on a flat wall (fix wall/gran): R_eff = R, m_eff = m, lever R, v_j = w_j = 0.
struct ContactKinematics {
  double nx, ny, nz, delta, R_eff, m_eff, lever_i, lever_j;
  double vx, vy, vz, sx, sy, sz, dwx, dwy, dwz;
};
// The springs of one contact (sliding and rolling in length, twist in radians), advanced in place.
struct ContactSprings {
  double ex = 0, ey = 0, ez = 0, rx = 0, ry = 0, rz = 0, twist = 0;
};
// The springs of contact q from the arrays of the models in use: sliding and rolling 3 per contact,
// twist 1 (the others are not read and may be null). Into `s` rather than returned: GCC 12
// vectorises the batch loop below only in this form (not for a ContactSprings returned by value).
template <Tangential T, bool Rolling, Twisting Tw>
inline void load_springs(const double* sliding, const double* rolling, const double* twist, std::size_t q,
                         ContactSprings& s) {
  if constexpr (T == Tangential::linear_history) s.ex = sliding[3 * q], s.ey = sliding[3 * q + 1], s.ez = sliding[3 * q + 2];
  if constexpr (Rolling) s.rx = rolling[3 * q], s.ry = rolling[3 * q + 1], s.rz = rolling[3 * q + 2];
  if constexpr (Tw != Twisting::none) s.twist = twist[q];
}
// The force on i (j gets minus it) and the torques on i and j.
struct ContactResponse {
  double Fx, Fy, Fz, Tix, Tiy, Tiz, Tjx, Tjy, Tjz;
};

// The granular law for one contact (LAMMPS pair_style granular / fix wall/gran, dem-model.md §1),
// in select form: the body of the batch loop below and of the fast wall kernel (fast/walls.cpp).
//   normal: F_n = max(kn delta - eta_n v_n, floor), v_n = v . n;
//   sliding: linear_history spring on v_tr (advance_spring) or linear_nohistory |F_t| =
//     min(mu_s |F_n|, eta_t |v_tr|) against v_tr, eta_t = xgamma_t eta_n; torque -lever n x F_t;
//   rolling (sds): spring on v_roll = R_eff dw x n, torque on i R_eff n x F_r, on j minus it;
//   twisting: M = -k_tw xi_tw - gamma_tw Omega capped at mu_tw |F_n|, Omega = dw . n; marshall:
//     k = k_t a^2/2, gamma = eta_t a^2/2, mu = 2/3 a mu_s with a = sqrt(R_eff delta).
template <Tangential T, bool Rolling, Twisting Tw>
[[gnu::always_inline]] inline ContactResponse contact_response(const LawConstants& c,
                                                                const ContactKinematics& k,
                                                                ContactSprings& spring) {
  constexpr bool has_torque = T != Tangential::none || Rolling || Tw != Twisting::none;
  const double nx = k.nx, ny = k.ny, nz = k.nz, delta = k.delta, R_eff = k.R_eff, m_eff = k.m_eff;
  const double v_n = k.vx * nx + k.vy * ny + k.vz * nz;
  // Contact radius a = sqrt(R_eff delta) (viscoelastic damping) or sqrt(kn m_eff)
  // (coeff_restitution).
  const double root = std::sqrt(c.c_ra * (R_eff * delta) + c.c_km * (c.kn * m_eff));
  const double eta_n = c.c_velocity + c.c_mass * m_eff + c.c_visco * m_eff * root + c.c_restitution * root;
  const double F_n = std::max(c.kn * delta - eta_n * v_n, c.F_n_floor);
  const double F_ncrit = std::abs(F_n);
  ContactResponse r{F_n * nx, F_n * ny, F_n * nz, 0, 0, 0, 0, 0, 0};

  if constexpr (has_torque) {
    const double eta_t = c.xgamma_t * eta_n;
    if constexpr (T != Tangential::none) {
      // v_t = v - v_n n; v_tr = v_t - s x n.
      const double sx = k.sx, sy = k.sy, sz = k.sz;
      const double vtrx = k.vx - v_n * nx - (sy * nz - sz * ny);
      const double vtry = k.vy - v_n * ny - (sz * nx - sx * nz);
      const double vtrz = k.vz - v_n * nz - (sx * ny - sy * nx);
      const double F_scrit = c.mu_s * F_ncrit;
      double Ftx = 0, Fty = 0, Ftz = 0;
      if constexpr (T == Tangential::linear_history) {
        advance_spring(spring.ex, spring.ey, spring.ez, nx, ny, nz, vtrx, vtry, vtrz, c.kt,
                       c.inv_kt, eta_t, F_scrit, c.u, c.dt_u, Ftx, Fty, Ftz);
      } else {
        // linear_nohistory: |F_t| = min(mu_s F_ncrit, eta_t |v_tr|) against v_tr.
        const double speed = std::sqrt(vtrx * vtrx + vtry * vtry + vtrz * vtrz);
        const double f_all = -std::min(F_scrit, eta_t * speed) / speed;
        const double f = speed > 0 ? f_all : 0.0;
        Ftx = f * vtrx;
        Fty = f * vtry;
        Ftz = f * vtrz;
      }
      r.Fx += Ftx;
      r.Fy += Fty;
      r.Fz += Ftz;
      // tau_t = -n x F_t times the levers.
      const double ttx = -(ny * Ftz - nz * Fty), tty = -(nz * Ftx - nx * Ftz),
                   ttz = -(nx * Fty - ny * Ftx);
      r.Tix = k.lever_i * ttx;
      r.Tiy = k.lever_i * tty;
      r.Tiz = k.lever_i * ttz;
      r.Tjx = k.lever_j * ttx;
      r.Tjy = k.lever_j * tty;
      r.Tjz = k.lever_j * ttz;
    }
    if constexpr (Rolling) {
      // v_roll = R_eff dw x n; F_r = -k_roll xi_r - gamma_roll v_roll, capped at mu_roll F_ncrit.
      const double dwx = k.dwx, dwy = k.dwy, dwz = k.dwz;
      const double vlx = R_eff * (dwy * nz - dwz * ny), vly = R_eff * (dwz * nx - dwx * nz),
                   vlz = R_eff * (dwx * ny - dwy * nx);
      const double F_rcrit = c.mu_roll * F_ncrit;
      double Frx, Fry, Frz;
      advance_spring(spring.rx, spring.ry, spring.rz, nx, ny, nz, vlx, vly, vlz, c.k_roll,
                     c.inv_k_roll, c.gamma_roll, F_rcrit, c.u, c.dt_u, Frx, Fry, Frz);
      const double trx = R_eff * (ny * Frz - nz * Fry), try_ = R_eff * (nz * Frx - nx * Frz),
                   trz = R_eff * (nx * Fry - ny * Frx);
      r.Tix += trx;
      r.Tiy += try_;
      r.Tiz += trz;
      r.Tjx -= trx;
      r.Tjy -= try_;
      r.Tjz -= trz;
    }
    if constexpr (Tw != Twisting::none) {
      double k_tw = c.k_twist, g_tw = c.gamma_twist, mu_tw = c.mu_twist;
      if constexpr (Tw == Twisting::marshall) {
        const double a_contact = std::sqrt(R_eff * delta);
        k_tw = 0.5 * c.kt * a_contact * a_contact;
        g_tw = 0.5 * eta_t * a_contact * a_contact;
        mu_tw = 2.0 / 3.0 * a_contact * c.mu_s;
      }
      const double Omega = k.dwx * nx + k.dwy * ny + k.dwz * nz;
      double e = spring.twist;
      e += Omega * c.dt_u;
      const double M_free = -k_tw * e - g_tw * Omega;
      const double M_crit = mu_tw * F_ncrit;
      const bool slip = std::abs(M_free) > M_crit;
      const double sign = Omega > 0 ? 1.0 : (Omega < 0 ? -1.0 : 0.0);
      const double M = slip ? -M_crit * sign : M_free;
      const double e_reset = -(M + g_tw * Omega) / k_tw;
      bool reset = c.u_twist * std::abs(M_free) > M_crit;
      if constexpr (Tw == Twisting::marshall) reset = reset && k_tw > 0;
      spring.twist = reset ? e_reset : e;
      r.Tix += M * nx;
      r.Tiy += M * ny;
      r.Tiz += M * nz;
      r.Tjx -= M * nx;
      r.Tjy -= M * ny;
      r.Tjz -= M * nz;
    }
  }
  return r;
}

// Returns the largest overlap ratio delta / min(R_i, R_j) of the batch. Uniform: every particle
// has the radius radius[0] and the mass mass[0] (monodisperse, one density), so R_i, R_j, m_i,
// m_j are loop constants and R_eff, m_eff are formed once, by the same expressions (the same bits
// as per contact), instead of four gathers and a division per contact. Sheared: the relative
// velocity takes the image's box velocity, v_i - v_j + (dvx, dvy, dvz) of the batch (remap v).
template <Tangential T, bool Rolling, Twisting Tw, bool Uniform, bool Sheared = false>
double contact_law_batch(const InteractionParams& law, const LawInputs& in, double dt,
                         bool update_history, ContactBatch& b) {
  constexpr bool has_torque = T != Tangential::none || Rolling || Tw != Twisting::none;
  const long n = static_cast<long>(b.size());
  const LawConstants c = law_constants(law, dt, update_history);
  const double* v = in.velocity;
  const double* w = in.omega;
  const double* R = in.radius;
  const double* m = in.mass;
  const double* xi_s = in.xi;
  const double* xi_r = in.xi_roll;
  const double* xi_tw = in.xi_twist;
  double *xs_x = b.xi_x, *xs_y = b.xi_y, *xs_z = b.xi_z;
  double *xr_x = b.roll_x, *xr_y = b.roll_y, *xr_z = b.roll_z;
  double* xt = b.twist;
  const std::uint32_t* qa = b.q;
  const std::uint32_t* ia = b.i;
  const std::uint32_t* ja = b.j;
  const double *rxa = b.rx, *rya = b.ry, *rza = b.rz, *r2a = b.r2;
  double *fxa = b.fx, *fya = b.fy, *fza = b.fz;
  double *tix = b.ti_x, *tiy = b.ti_y, *tiz = b.ti_z;
  double *tjx = b.tj_x, *tjy = b.tj_y, *tjz = b.tj_z;
  double overlap = 0;
  const double R_uniform = Uniform ? R[0] : 0.0, m_uniform = Uniform ? m[0] : 0.0;

#pragma omp simd reduction(max : overlap)
  for (long t = 0; t < n; ++t) {
    const std::size_t i = ia[t], j = ja[t], q = qa[t];
    // Divisions and roots bound the loop's speed (a few cycles each per lane): n takes one
    // reciprocal, R_eff and m_eff share one (each within an ulp or two of the direct quotient).
    // r itself is the correctly rounded sqrt(r^2) the touching test used: delta = R_i + R_j - r
    // cancels, so r must not carry an extra rounding.
    const double r = std::sqrt(r2a[t]);
    const double inv_r = 1.0 / r;
    ContactKinematics k;
    k.nx = rxa[t] * inv_r, k.ny = rya[t] * inv_r, k.nz = rza[t] * inv_r;  // n = r_ij / r
    const double Ri = Uniform ? R_uniform : R[i], Rj = Uniform ? R_uniform : R[j];
    const double mi = Uniform ? m_uniform : m[i], mj = Uniform ? m_uniform : m[j];
    k.delta = Ri + Rj - r;
    const double inv_sums = 1.0 / ((Ri + Rj) * (mi + mj));
    k.R_eff = Ri * Rj * (mi + mj) * inv_sums;
    k.m_eff = mi * mj * (Ri + Rj) * inv_sums;
    k.lever_i = Ri - 0.5 * k.delta;
    k.lever_j = Rj - 0.5 * k.delta;
    k.vx = v[3 * i] - v[3 * j], k.vy = v[3 * i + 1] - v[3 * j + 1], k.vz = v[3 * i + 2] - v[3 * j + 2];
    if constexpr (Sheared) k.vx += b.dvx[t], k.vy += b.dvy[t], k.vz += b.dvz[t];
    k.sx = k.sy = k.sz = k.dwx = k.dwy = k.dwz = 0;
    if constexpr (has_torque) {
      const double wix = w[3 * i], wiy = w[3 * i + 1], wiz = w[3 * i + 2];
      const double wjx = w[3 * j], wjy = w[3 * j + 1], wjz = w[3 * j + 2];
      k.sx = Ri * wix + Rj * wjx, k.sy = Ri * wiy + Rj * wjy, k.sz = Ri * wiz + Rj * wjz;
      k.dwx = wix - wjx, k.dwy = wiy - wjy, k.dwz = wiz - wjz;
    }
    ContactSprings spring;
    load_springs<T, Rolling, Tw>(xi_s, xi_r, xi_tw, q, spring);
    const ContactResponse f = contact_response<T, Rolling, Tw>(c, k, spring);
    // The springs after this step (unchanged without update_history: every select kept them).
    if constexpr (T == Tangential::linear_history) xs_x[t] = spring.ex, xs_y[t] = spring.ey, xs_z[t] = spring.ez;
    if constexpr (Rolling) xr_x[t] = spring.rx, xr_y[t] = spring.ry, xr_z[t] = spring.rz;
    if constexpr (Tw != Twisting::none) xt[t] = spring.twist;
    fxa[t] = f.Fx;
    fya[t] = f.Fy;
    fza[t] = f.Fz;
    tix[t] = f.Tix;
    tiy[t] = f.Tiy;
    tiz[t] = f.Tiz;
    tjx[t] = f.Tjx;
    tjy[t] = f.Tjy;
    tjz[t] = f.Tjz;
    overlap = std::max(overlap, k.delta / std::min(Ri, Rj));
  }
  return overlap;
}

// The one runtime -> compile-time dispatch on the feature set, for pairs and walls alike:
// calls f.template operator()<T, Rolling, Tw>() for the law's tangential, rolling and twisting
// models.
template <typename F>
void dispatch_features(const InteractionParams& law, F&& f) {
  auto with_twist = [&]<Tangential T, bool Rl>() {
    switch (law.twisting) {
      case Twisting::none: return f.template operator()<T, Rl, Twisting::none>();
      case Twisting::sds: return f.template operator()<T, Rl, Twisting::sds>();
      case Twisting::marshall: return f.template operator()<T, Rl, Twisting::marshall>();
    }
  };
  auto with_roll = [&]<Tangential T>() {
    if (law.rolling == Rolling::sds) with_twist.template operator()<T, true>();
    else with_twist.template operator()<T, false>();
  };
  switch (law.tangential) {
    case Tangential::none: with_roll.template operator()<Tangential::none>(); break;
    case Tangential::linear_history: with_roll.template operator()<Tangential::linear_history>(); break;
    case Tangential::linear_nohistory: with_roll.template operator()<Tangential::linear_nohistory>(); break;
  }
}

}  // namespace jampack::fast
