#include "reference/contacts.hpp"

#include <algorithm>
#include <cmath>

#include "reference/contact_law.hpp"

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
      const double eta_n = normal_eta(law, m_eff, a_contact);
      double F_n = law.kn * delta - eta_n * v_n;
      if (law.limit_damping && F_n < 0) F_n = 0;
      const double F_ncrit = std::abs(F_n);  // Coulomb reference: total normal force

      // Tangential (§1.3), and its torques with levers R - delta/2.
      const double eta_t = law.xgamma_t * eta_n;
      const Vec F_t = sliding_force(law, h.xi, nrm, v_tr, eta_t, F_ncrit, dt, update_history);
      const Vec F = F_n * nrm + F_t;
      const Vec tau_t = -nrm.cross(F_t);
      Vec tau_i = (Ri - 0.5 * delta) * tau_t, tau_j = (Rj - 0.5 * delta) * tau_t;

      // Rolling, sds (§1.4): torque R_eff n x F_r on i, the opposite on j.
      if (law.rolling == Rolling::sds) {
        const Vec v_roll = R_eff * (wi - wj).cross(nrm);
        const Vec tau_r =
            R_eff * nrm.cross(rolling_force(law, h.xi_roll, nrm, v_roll, F_ncrit, dt, update_history));
        tau_i += tau_r;
        tau_j -= tau_r;
      }

      // Twisting (§1.5): moment M n on i, the opposite on j.
      if (law.twisting != Twisting::none) {
        const double M = twisting_moment(law, h.xi_twist, (wi - wj).dot(nrm), F_ncrit, a_contact,
                                         eta_t, dt, update_history);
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
