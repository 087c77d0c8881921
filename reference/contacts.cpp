#include "reference/contacts.hpp"

#include <algorithm>
#include <cmath>

#include "reference/contact_law.hpp"

namespace jampack::reference {
namespace {

using Vec = Eigen::Vector3d;

Vec vec3(const std::vector<double>& v, std::size_t i) { return {v[3 * i], v[3 * i + 1], v[3 * i + 2]}; }

// Whether every periodic image of the separation d = H ds is at least `cutoff` long, so that the
// pair cannot touch (a sufficient test: it only ever skips pairs whose minimum image is >= cutoff).
// Any image is H (s + n), s = ds reduced to [-1/2, 1/2]^3; its component along the unit normal of
// the faces spanned by the other two cell vectors is (s_a + n_a) w_a (w_a the perpendicular
// width). For n_a = 0 that is |s_a| w_a, for n_a != 0 at least w_a / 2. So if some axis has
// |s_a| w_a >= cutoff and w_a / 2 >= cutoff, no image is shorter than cutoff. Without z
// periodicity the images keep d_z: |d_z| >= cutoff suffices.
bool no_image_within(const Vec& widths, const Vec& ds, double d_z, double cutoff, bool periodic_z) {
  if (!periodic_z) return std::abs(d_z) >= cutoff;
  for (int a = 0; a < 3; ++a) {
    const double reduced = std::abs(ds(a) - std::nearbyint(ds(a)));
    if (reduced * widths(a) >= cutoff && 0.5 * widths(a) >= cutoff) return true;
  }
  return false;
}

}  // namespace

ContactForces contact_forces(const Box& box, const Particles& p, const std::vector<double>& mass,
                             const InteractionParams& law, HistoryMap& history, double dt,
                             bool update_history, bool per_particle_virial, bool periodic_z,
                             const Eigen::Matrix3d& box_rate) {
  const bool sheared = (box_rate.array() != 0.0).any();
  const std::size_t n = p.size();
  ContactForces out;
  out.force.assign(3 * n, 0.0);
  out.torque.assign(3 * n, 0.0);
  out.contacts.assign(n, 0);
  if (per_particle_virial) out.particle_virial.assign(9 * n, 0.0);
  double r_max = 0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const Vec widths = box.perpendicular_widths();
  std::vector<Vec> fractional(n);  // H^-1 x (unwrapped): pair differences are H^-1 d
  for (std::size_t i = 0; i < n; ++i) fractional[i] = box.inverse() * vec3(p.position, i);
  // The springs of the pairs in contact now; separated pairs lose theirs (all springs zeroed).
  HistoryMap touching;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      // i is the smaller id (the side the history is stored from).
      const std::size_t i = p.id[a] < p.id[b] ? a : b, j = p.id[a] < p.id[b] ? b : a;
      const Vec d = vec3(p.position, i) - vec3(p.position, j);
      // (a margin of 1e-9 over the contact distance: the rounding of the fractional difference
      // never decides)
      if (no_image_within(widths, fractional[i] - fractional[j], d(2), 2 * r_max * (1 + 1e-9), periodic_z)) continue;
      const Vec r_ij = box.minimum_image(d, periodic_z);
      const double r = r_ij.norm();
      const double Ri = p.radius[i], Rj = p.radius[j];
      if (!(r < Ri + Rj)) continue;
      const auto key = std::make_pair(p.id[i], p.id[j]);
      const auto earlier = history.find(key);
      PairHistory& h = touching.emplace(key, earlier != history.end() ? earlier->second : PairHistory{}).first->second;
      // Geometry (§1.1): normal, overlap, effective radius and mass, torque levers R - delta/2;
      // relative motion v_r = v_i - v_j, slip of the contact point v_tr = v_t - (R_i w_i + R_j w_j)
      // x n (full radii).
      ContactState contact;
      contact.n = r_ij / r;
      contact.delta = Ri + Rj - r;
      contact.R_eff = Ri * Rj / (Ri + Rj);
      contact.m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
      contact.lever_i = Ri - 0.5 * contact.delta;
      contact.lever_j = Rj - 0.5 * contact.delta;
      const Vec wi = vec3(p.omega, i), wj = vec3(p.omega, j);
      contact.v = vec3(p.velocity, i) - vec3(p.velocity, j);
      if (sheared) {  // the image's velocity: + H_dot n, n = H^-1 (r_ij - d) (an integer vector)
        const Vec n = (box.inverse() * (r_ij - d)).array().round().matrix();
        contact.v += box_rate * n;
      }
      contact.spin = Ri * wi + Rj * wj;
      contact.dw = wi - wj;
      const ContactResponse f = contact_law(law, contact, h, dt, update_history);
      const Vec& F = f.F;
      const double delta = contact.delta;

      for (int c = 0; c < 3; ++c) {
        out.force[3 * i + c] += F(c);
        out.force[3 * j + c] -= F(c);
        out.torque[3 * i + c] += f.tau_i(c);
        out.torque[3 * j + c] += f.tau_j(c);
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
  history.swap(touching);
  return out;
}

}  // namespace jampack::reference
