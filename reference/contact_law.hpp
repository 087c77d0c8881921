// The pieces of the granular contact law shared by the reference pair (reference/contacts.cpp)
// and wall (reference/walls.cpp) kernels: LAMMPS pair_style granular / fix wall/gran granular,
// 2022-01-06 (dem-model.md §1). The callers supply the contact's geometry and relative motion
// (a wall is a second body at rest, infinitely heavy and flat); these functions apply the law.
// The fast kernels keep their own copy (fast/contact_law.hpp, contact_response, for pairs and
// walls alike), so that the gate compares two independent codes.
#pragma once
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/contact_params.hpp"

namespace jampack::reference {

// The springs of one contact, stored from body i's side.
struct PairHistory {
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();       // tangential spring, length
  Eigen::Vector3d xi_roll = Eigen::Vector3d::Zero();  // rolling spring, length
  double xi_twist = 0;                                // twist angle, radians
};

// Removes the component of a spring along the current normal and restores its length: Luding,
// Granular Matter 10, 235 (2008), eq. 17, applied by LAMMPS when |spring . n| k > 1e-10 F_crit
// (dem-model.md §1.3 step 1, §1.4 step 1).
inline void rotate_into_tangent_plane(Eigen::Vector3d& spring, const Eigen::Vector3d& n, double k,
                                      double f_crit) {
  const double along = spring.dot(n);
  if (std::abs(along) * k > 1e-10 * f_crit) {
    const double length = spring.norm();
    spring -= along * n;
    const double projected = spring.norm();
    spring *= projected > 0 ? length / projected : 0.0;
  }
}

// Normal viscous coefficient eta_n (mass/time) by damping model (§1.2); a_contact = sqrt(R_eff
// delta) enters the viscoelastic model.
inline double normal_eta(const InteractionParams& law, double m_eff, double a_contact) {
  switch (law.damping) {
    case Damping::velocity: return law.gamma_n;
    case Damping::mass_velocity: return law.gamma_n * m_eff;
    case Damping::viscoelastic: return law.gamma_n * m_eff * a_contact;
    case Damping::coeff_restitution: return normal_gamma(law, m_eff);
  }
  return 0;
}

// Tangential force (§1.3) from the contact-point slip v_tr: linear_history with the frame
// correction, the explicit increment xi += v_tr dt and the Coulomb cap mu_s F_ncrit with the
// spring reset to the capped force (Luding eq. 20; a zero spring gives no capped force, as
// LAMMPS); linear_nohistory: |F_t| = min(mu_s F_ncrit, eta_t |v_tr|) against v_tr.
inline Eigen::Vector3d sliding_force(const InteractionParams& law, Eigen::Vector3d& xi,
                                     const Eigen::Vector3d& n, const Eigen::Vector3d& v_tr,
                                     double eta_t, double F_ncrit, double dt, bool update) {
  Eigen::Vector3d F_t = Eigen::Vector3d::Zero();
  const double F_scrit = law.mu_s * F_ncrit;
  if (law.tangential == Tangential::linear_history) {
    if (update) {
      rotate_into_tangent_plane(xi, n, law.kt, F_scrit);
      xi += v_tr * dt;
    }
    F_t = -law.kt * xi - eta_t * v_tr;
    const double F_t_mag = F_t.norm();
    if (F_t_mag > F_scrit) {
      if (xi.norm() != 0) {
        F_t *= F_scrit / F_t_mag;
        if (update) xi = -(F_t + eta_t * v_tr) / law.kt;
      } else {
        F_t.setZero();
      }
    }
  } else if (law.tangential == Tangential::linear_nohistory) {
    const double v = v_tr.norm();
    if (v > 0) F_t = -std::min(F_scrit, eta_t * v) * v_tr / v;
  }
  return F_t;
}

// Rolling pseudo-force, sds (§1.4): F_r = -k_roll xi_r - gamma_roll v_roll capped at
// mu_roll F_ncrit, with v_roll = R_eff (w_i - w_j) x n (Wang et al., Particuology 23, 49 (2015),
// eq. 31). The torque on i is R_eff n x F_r; no force, no virial.
inline Eigen::Vector3d rolling_force(const InteractionParams& law, Eigen::Vector3d& xi_roll,
                                     const Eigen::Vector3d& n, const Eigen::Vector3d& v_roll,
                                     double F_ncrit, double dt, bool update) {
  if (update) {
    rotate_into_tangent_plane(xi_roll, n, law.k_roll, law.mu_roll * F_ncrit);
    xi_roll += v_roll * dt;
  }
  Eigen::Vector3d F_r = -law.k_roll * xi_roll - law.gamma_roll * v_roll;
  const double F_r_mag = F_r.norm(), F_rcrit = law.mu_roll * F_ncrit;
  if (F_r_mag > F_rcrit) {
    // As for sliding: a spring of zero length (a new contact, or LAMMPS's setup call) gives no
    // capped force at all, not F_rcrit.
    if (xi_roll.norm() != 0) {
      F_r *= F_rcrit / F_r_mag;
      if (update) xi_roll = -(F_r + law.gamma_roll * v_roll) / law.k_roll;
    } else {
      F_r.setZero();
    }
  }
  return F_r;
}

// Twisting moment (§1.5) for the relative spin Omega = (w_i - w_j) . n: M = -k_tw xi_tw -
// gamma_tw Omega capped at mu_tw F_ncrit (Marshall 2009 eqs. 30, 34, 44); sds uses the given
// constants, marshall k = k_t a^2/2, gamma = eta_t a^2/2, mu = 2/3 a mu_s (a = contact radius).
inline double twisting_moment(const InteractionParams& law, double& xi_twist, double Omega,
                              double F_ncrit, double a_contact, double eta_t, double dt,
                              bool update) {
  double k_tw = law.k_twist, g_tw = law.gamma_twist, mu_tw = law.mu_twist;
  if (law.twisting == Twisting::marshall) {
    k_tw = 0.5 * law.kt * a_contact * a_contact;
    g_tw = 0.5 * eta_t * a_contact * a_contact;
    mu_tw = 2.0 / 3.0 * a_contact * law.mu_s;
  }
  if (update) xi_twist += Omega * dt;
  double M = -k_tw * xi_twist - g_tw * Omega;
  const double M_crit = mu_tw * F_ncrit;
  if (std::abs(M) > M_crit) {
    const double sign = Omega > 0 ? 1.0 : (Omega < 0 ? -1.0 : 0.0);
    M = -M_crit * sign;
    if (update && k_tw > 0) xi_twist = -(M + g_tw * Omega) / k_tw;
  }
  return M;
}

// One contact as the law sees it, from body i (twin: fast/contact_law.hpp, ContactKinematics).
//   two spheres: n = r_ij / r, delta = R_i + R_j - r, R_eff = R_i R_j / (R_i + R_j),
//     m_eff = m_i m_j / (m_i + m_j), levers R_i - delta/2 and R_j - delta/2;
//   a sphere on a flat wall (fix wall/gran): R_eff = R, m_eff = m, lever R, the wall at rest.
struct ContactState {
  Eigen::Vector3d n;             // unit normal, from j (or the wall) to i
  double delta, R_eff, m_eff;    // overlap (length), effective radius and mass
  double lever_i, lever_j;       // levers of the sliding torque on i and on j
  Eigen::Vector3d v;             // relative velocity v_i - v_j
  Eigen::Vector3d spin;          // R_i w_i + R_j w_j: the contact point slips at v_t - spin x n
  Eigen::Vector3d dw;            // w_i - w_j
};
struct ContactResponse {
  Eigen::Vector3d F, tau_i, tau_j;  // force on i (j gets -F), torques on i and j
};

// The whole law for one contact (dem-model.md §1): normal, sliding, rolling, twisting. The
// springs in h advance by dt if update.
inline ContactResponse contact_law(const InteractionParams& law, const ContactState& c,
                                   PairHistory& h, double dt, bool update) {
  const Eigen::Vector3d& n = c.n;
  const double a_contact = std::sqrt(c.R_eff * c.delta);  // contact radius
  // Relative motion (§1.1): normal part v_n, slip of the contact point v_tr = v_t - spin x n.
  const double v_n = c.v.dot(n);
  const Eigen::Vector3d v_t = c.v - v_n * n;
  const Eigen::Vector3d v_tr = v_t - c.spin.cross(n);

  // Normal force (§1.2): F_n = k_n delta - eta_n v_n, eta_n by damping model.
  const double eta_n = normal_eta(law, c.m_eff, a_contact);
  double F_n = law.kn * c.delta - eta_n * v_n;
  if (law.limit_damping && F_n < 0) F_n = 0;
  const double F_ncrit = std::abs(F_n);  // Coulomb reference: total normal force

  // Tangential (§1.3), and its torques -lever n x F_t.
  const double eta_t = law.xgamma_t * eta_n;
  const Eigen::Vector3d F_t = sliding_force(law, h.xi, n, v_tr, eta_t, F_ncrit, dt, update);
  const Eigen::Vector3d tau_t = -n.cross(F_t);
  ContactResponse r{F_n * n + F_t, c.lever_i * tau_t, c.lever_j * tau_t};

  // Rolling, sds (§1.4): v_roll = R_eff dw x n; torque R_eff n x F_r on i, the opposite on j.
  if (law.rolling == Rolling::sds) {
    const Eigen::Vector3d tau_r =
        c.R_eff * n.cross(rolling_force(law, h.xi_roll, n, c.R_eff * c.dw.cross(n), F_ncrit, dt, update));
    r.tau_i += tau_r;
    r.tau_j -= tau_r;
  }

  // Twisting (§1.5): Omega = dw . n; moment M n on i, the opposite on j.
  if (law.twisting != Twisting::none) {
    const double M = twisting_moment(law, h.xi_twist, c.dw.dot(n), F_ncrit, a_contact, eta_t, dt, update);
    r.tau_i += M * n;
    r.tau_j -= M * n;
  }
  return r;
}

}  // namespace jampack::reference
