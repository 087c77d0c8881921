#include "reference/contacts.hpp"

#include <algorithm>
#include <cmath>

#include "reference/frame_correction.hpp"

namespace jampack::reference {
namespace {

using Vec = Eigen::Vector3d;

Vec vec3(const std::vector<double>& v, std::size_t i) { return {v[3 * i], v[3 * i + 1], v[3 * i + 2]}; }

}  // namespace

ContactForces contact_forces(const Box& box, const Particles& p, const std::vector<double>& mass,
                             const InteractionParams& law, HistoryMap& history, double dt,
                             bool update_history, bool per_particle_virial, bool periodic_z) {
  const std::size_t n = p.size();
  ContactForces out;
  out.force.assign(3 * n, 0.0);
  out.torque.assign(3 * n, 0.0);
  out.contacts.assign(n, 0);
  if (per_particle_virial) out.particle_virial.assign(9 * n, 0.0);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      // i is the smaller id (the side the history is stored from).
      const std::size_t i = p.id[a] < p.id[b] ? a : b, j = p.id[a] < p.id[b] ? b : a;
      const auto key = std::make_pair(p.id[i], p.id[j]);
      const Vec r_ij = box.minimum_image(vec3(p.position, i) - vec3(p.position, j), periodic_z);
      const double r = r_ij.norm();
      const double Ri = p.radius[i], Rj = p.radius[j];
      if (!(r < Ri + Rj)) {
        history.erase(key);  // separated: all springs are zeroed
        continue;
      }
      PairHistory& h = history[key];
      // Geometry (§1.1): normal, overlap, effective radius and mass, contact radius.
      const Vec nrm = r_ij / r;
      const double delta = Ri + Rj - r;
      const double R_eff = Ri * Rj / (Ri + Rj);
      const double m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
      const double a_contact = std::sqrt(R_eff * delta);
      // Relative velocities: v_r = v_i - v_j, normal part v_n, slip of the contact point
      // v_tr = v_t - (R_i w_i + R_j w_j) x n (full radii, §1.1).
      const Vec wi = vec3(p.omega, i), wj = vec3(p.omega, j);
      const Vec v_r = vec3(p.velocity, i) - vec3(p.velocity, j);
      const double v_n = v_r.dot(nrm);
      const Vec v_t = v_r - v_n * nrm;
      const Vec v_tr = v_t - (Ri * wi + Rj * wj).cross(nrm);

      // Normal force (§1.2): F_n = k_n delta - eta_n v_n, eta_n by damping model.
      double eta_n = 0;
      switch (law.damping) {
        case Damping::velocity: eta_n = law.gamma_n; break;
        case Damping::mass_velocity: eta_n = law.gamma_n * m_eff; break;
        case Damping::viscoelastic: eta_n = law.gamma_n * m_eff * a_contact; break;
        case Damping::coeff_restitution: eta_n = normal_gamma(law, m_eff); break;
      }
      double F_n = law.kn * delta - eta_n * v_n;
      if (law.limit_damping && F_n < 0) F_n = 0;
      const double F_ncrit = std::abs(F_n);  // Coulomb reference: total normal force

      // Tangential (§1.3): linear_history with frame correction, explicit increment, Coulomb
      // cap mu_s F_ncrit with the spring reset to the capped force (Luding eq. 20);
      // linear_nohistory: |F_t| = min(mu_s F_ncrit, eta_t |v_tr|) against v_tr.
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
        const double v = v_tr.norm();
        if (v > 0) F_t = -std::min(F_scrit, eta_t * v) * v_tr / v;
      }

      // Total force on i and the torques of the tangential force, levers R - delta/2 (§1.3).
      const Vec F = F_n * nrm + F_t;
      const Vec tau_t = -nrm.cross(F_t);
      Vec tau_i = (Ri - 0.5 * delta) * tau_t, tau_j = (Rj - 0.5 * delta) * tau_t;

      // Rolling, sds (§1.4): v_roll = R_eff (w_i - w_j) x n (Wang et al., Particuology 23, 49
      // (2015), eq. 31); pseudo-force F_r = -k_roll xi_r - gamma_roll v_roll capped at
      // mu_roll F_ncrit; torque R_eff n x F_r on
      // i, the opposite on j; no force, no virial.
      if (law.rolling == Rolling::sds) {
        const Vec v_roll = R_eff * (wi - wj).cross(nrm);
        if (update_history) {
          rotate_into_tangent_plane(h.xi_roll, nrm, law.k_roll, law.mu_roll * F_ncrit);
          h.xi_roll += v_roll * dt;
        }
        Vec F_r = -law.k_roll * h.xi_roll - law.gamma_roll * v_roll;
        const double F_r_mag = F_r.norm(), F_rcrit = law.mu_roll * F_ncrit;
        if (F_r_mag > F_rcrit) {
          // As for sliding: a spring of zero length (a new contact, or LAMMPS's setup call)
          // gives no capped force at all, not F_rcrit.
          if (h.xi_roll.norm() != 0) {
            F_r *= F_rcrit / F_r_mag;
            if (update_history) h.xi_roll = -(F_r + law.gamma_roll * v_roll) / law.k_roll;
          } else {
            F_r.setZero();
          }
        }
        const Vec tau_r = R_eff * nrm.cross(F_r);
        tau_i += tau_r;
        tau_j -= tau_r;
      }

      // Twisting (§1.5): Omega = (w_i - w_j) . n; M = -k_tw xi_tw - gamma_tw Omega capped at
      // mu_tw F_ncrit (Marshall 2009 eqs. 30, 34, 44); sds uses the given constants, marshall
      // k = k_t a^2/2, gamma = eta_t a^2/2, mu = 2/3 a mu_s.
      if (law.twisting != Twisting::none) {
        double k_tw = law.k_twist, g_tw = law.gamma_twist, mu_tw = law.mu_twist;
        if (law.twisting == Twisting::marshall) {
          k_tw = 0.5 * law.kt * a_contact * a_contact;
          g_tw = 0.5 * eta_t * a_contact * a_contact;
          mu_tw = 2.0 / 3.0 * a_contact * law.mu_s;
        }
        const double Omega = (wi - wj).dot(nrm);
        if (update_history) h.xi_twist += Omega * dt;
        double M = -k_tw * h.xi_twist - g_tw * Omega;
        const double M_crit = mu_tw * F_ncrit;
        if (std::abs(M) > M_crit) {
          const double sign = Omega > 0 ? 1.0 : (Omega < 0 ? -1.0 : 0.0);
          M = -M_crit * sign;
          if (update_history && k_tw > 0) h.xi_twist = -(M + g_tw * Omega) / k_tw;
        }
        tau_i += M * nrm;
        tau_j -= M * nrm;
      }

      for (int c = 0; c < 3; ++c) {
        out.force[3 * i + c] += F(c);
        out.force[3 * j + c] -= F(c);
        out.torque[3 * i + c] += tau_i(c);
        out.torque[3 * j + c] += tau_j(c);
      }
      const Eigen::Matrix3d W = r_ij * F.transpose();
      out.virial += W;
      if (per_particle_virial)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            out.particle_virial[9 * i + 3 * r + c] += 0.5 * W(r, c);
            out.particle_virial[9 * j + 3 * r + c] += 0.5 * W(r, c);
          }
      ++out.contacts[i];
      ++out.contacts[j];
      ++out.n_contacts;
      out.max_overlap_ratio = std::max(out.max_overlap_ratio, delta / std::min(Ri, Rj));
    }
  return out;
}

}  // namespace jampack::reference
