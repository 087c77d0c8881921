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
    // The pair law with the wall as body j at rest: m_eff = m_i, R_eff = R_i, the full radius as
    // the lever of the tangential force (fix wall/gran); the contact point slips at
    // v_t - (R w) x n.
    const double r = std::abs(dz);
    ContactState contact;
    contact.n = Vec(0, 0, dz / r);
    contact.delta = R - r;
    contact.R_eff = R;
    contact.m_eff = mass[i];
    contact.lever_i = R;
    contact.lever_j = 0;
    const Vec w = vec3(p.omega, i);
    contact.v = vec3(p.velocity, i);
    contact.spin = R * w;
    contact.dw = w;
    const ContactResponse f = contact_law(law, contact, h, dt, update_history);
    const Vec& F = f.F;
    const Vec& tau = f.tau_i;
    const double delta = contact.delta;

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
