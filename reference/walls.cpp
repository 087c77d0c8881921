#include "reference/walls.hpp"

#include <algorithm>
#include <cmath>

#include "reference/frame_correction.hpp"

namespace jampack::reference {
namespace {
using Vec = Eigen::Vector3d;
Vec vec3(const std::vector<double>& v, std::size_t i) { return {v[3 * i], v[3 * i + 1], v[3 * i + 2]}; }
constexpr double far_away = 1e20;  // LAMMPS's BIG for a missing wall
}  // namespace

void add_wall_forces(const WallParams& walls, const Particles& p, const std::vector<double>& mass,
                     WallHistoryMap& history, double dt, bool update_history, ContactForces& out) {
  const InteractionParams& law = walls.law;
  const double z_lo = walls.lower ? walls.z_lower : -far_away;
  const double z_hi = walls.upper ? walls.z_upper : far_away;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double z = p.position[3 * i + 2], R = p.radius[i];
    // Signed distance from the nearer wall (positive above a floor, negative below a ceiling).
    const double below = z - z_lo, above = z_hi - z;
    const double dz = below < above ? below : -above;
    if (dz * dz > R * R) {
      history.erase(p.id[i]);
      continue;
    }
    PairHistory& h = history[p.id[i]];
    const double r = std::abs(dz);
    const Vec nrm(0, 0, dz / r);
    const double delta = R - r;
    const double R_eff = R, m_eff = mass[i];
    const double a_contact = std::sqrt(R_eff * delta);
    const Vec w = vec3(p.omega, i), v = vec3(p.velocity, i);
    const double v_n = v.dot(nrm);
    const Vec v_t = v - v_n * nrm;
    const Vec v_tr = v_t - (R * w).cross(nrm);  // slip of the contact point over the wall

    // Normal: F_n = k_n delta - eta_n v_n, eta_n by damping model with m_eff = m_i.
    double eta_n = 0;
    switch (law.damping) {
      case Damping::velocity: eta_n = law.gamma_n; break;
      case Damping::mass_velocity: eta_n = law.gamma_n * m_eff; break;
      case Damping::viscoelastic: eta_n = law.gamma_n * m_eff * a_contact; break;
      case Damping::coeff_restitution: eta_n = normal_gamma(law, m_eff); break;
    }
    double F_n = law.kn * delta - eta_n * v_n;
    if (law.limit_damping && F_n < 0) F_n = 0;
    const double F_ncrit = std::abs(F_n);

    // Tangential, as between particles (Luding frame correction, Coulomb cap and reset).
    Vec F_t = Vec::Zero();
    const double eta_t = law.xgamma_t * eta_n;
    const double F_scrit = law.mu_s * F_ncrit;
    if (law.tangential == Tangential::linear_history) {
      if (update_history) {
        rotate_into_tangent_plane(h.xi, nrm, law.kt, F_scrit);
        h.xi += v_tr * dt;
      }
      F_t = -law.kt * h.xi - eta_t * v_tr;
      const double F_t_mag = F_t.norm();
      if (F_t_mag > F_scrit) {
        if (h.xi.norm() != 0) {
          F_t *= F_scrit / F_t_mag;
          if (update_history) h.xi = -(F_t + eta_t * v_tr) / law.kt;
        } else {
          F_t.setZero();
        }
      }
    } else if (law.tangential == Tangential::linear_nohistory) {
      const double speed = v_tr.norm();
      if (speed > 0) F_t = -std::min(F_scrit, eta_t * speed) * v_tr / speed;
    }
    const Vec F = F_n * nrm + F_t;
    Vec tau = -R * nrm.cross(F_t);  // lever: the full radius (fix wall/gran)

    // Rolling, sds: v_roll = R_eff w x n, pseudo-force capped at mu_roll F_ncrit,
    // torque R_eff n x F_r.
    if (law.rolling == Rolling::sds) {
      const Vec v_roll = R_eff * w.cross(nrm);
      if (update_history) {
        rotate_into_tangent_plane(h.xi_roll, nrm, law.k_roll, law.mu_roll * F_ncrit);
        h.xi_roll += v_roll * dt;
      }
      Vec F_r = -law.k_roll * h.xi_roll - law.gamma_roll * v_roll;
      const double F_r_mag = F_r.norm(), F_rcrit = law.mu_roll * F_ncrit;
      if (F_r_mag > F_rcrit) {
        if (h.xi_roll.norm() != 0) {
          F_r *= F_rcrit / F_r_mag;
          if (update_history) h.xi_roll = -(F_r + law.gamma_roll * v_roll) / law.k_roll;
        } else {
          F_r.setZero();
        }
      }
      tau += R_eff * nrm.cross(F_r);
    }

    // Twisting: Omega = w . n; M = -k_tw xi_tw - gamma_tw Omega capped at mu_tw F_ncrit.
    if (law.twisting != Twisting::none) {
      double k_tw = law.k_twist, g_tw = law.gamma_twist, mu_tw = law.mu_twist;
      if (law.twisting == Twisting::marshall) {
        k_tw = 0.5 * law.kt * a_contact * a_contact;
        g_tw = 0.5 * eta_t * a_contact * a_contact;
        mu_tw = 2.0 / 3.0 * a_contact * law.mu_s;
      }
      const double Omega = w.dot(nrm);
      if (update_history) h.xi_twist += Omega * dt;
      double M = -k_tw * h.xi_twist - g_tw * Omega;
      const double M_crit = mu_tw * F_ncrit;
      if (std::abs(M) > M_crit) {
        const double sign = Omega > 0 ? 1.0 : (Omega < 0 ? -1.0 : 0.0);
        M = -M_crit * sign;
        if (update_history && k_tw > 0) h.xi_twist = -(M + g_tw * Omega) / k_tw;
      }
      tau += M * nrm;
    }

    for (int c = 0; c < 3; ++c) {
      out.force[3 * i + c] += F(c);
      out.torque[3 * i + c] += tau(c);
    }
    out.wall_force += F;
    ++out.n_wall_contacts;
    out.max_overlap_ratio = std::max(out.max_overlap_ratio, delta / R);
  }
}

}  // namespace jampack::reference
