#include "reference/walls.hpp"

#include <algorithm>
#include <cmath>

#include "reference/contact_law.hpp"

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
    const double eta_n = normal_eta(law, m_eff, a_contact);
    double F_n = law.kn * delta - eta_n * v_n;
    if (law.limit_damping && F_n < 0) F_n = 0;
    const double F_ncrit = std::abs(F_n);

    // Tangential, as between particles; the lever is the full radius (fix wall/gran).
    const double eta_t = law.xgamma_t * eta_n;
    const Vec F_t = sliding_force(law, h.xi, nrm, v_tr, eta_t, F_ncrit, dt, update_history);
    const Vec F = F_n * nrm + F_t;
    Vec tau = -R * nrm.cross(F_t);

    // Rolling, sds: v_roll = R_eff w x n, torque R_eff n x F_r.
    if (law.rolling == Rolling::sds)
      tau += R_eff * nrm.cross(rolling_force(law, h.xi_roll, nrm, R_eff * w.cross(nrm), F_ncrit, dt,
                                             update_history));

    // Twisting: Omega = w . n.
    if (law.twisting != Twisting::none)
      tau += twisting_moment(law, h.xi_twist, w.dot(nrm), F_ncrit, a_contact, eta_t, dt,
                             update_history) *
             nrm;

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
