// The pieces of the granular contact law shared by the reference pair (reference/contacts.cpp)
// and wall (reference/walls.cpp) kernels: LAMMPS pair_style granular / fix wall/gran granular,
// 2022-01-06 (dem-model.md §1). The callers supply the contact's geometry and relative motion
// (a wall is a second body at rest, infinitely heavy and flat); these functions apply the law.
// The fast kernels keep their own copies (fast/contact_law.hpp for pairs, fast/walls.cpp with
// fast/frame_correction.hpp for walls), so that the gate compares two
// independent codes.
#pragma once
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/contact_params.hpp"

namespace jampack::reference {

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

}  // namespace jampack::reference
