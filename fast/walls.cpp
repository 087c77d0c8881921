#include "fast/walls.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "fast/frame_correction.hpp"

namespace jampack::fast {
namespace {

using Vec = Eigen::Vector3d;
inline Vec load3(const double* a, std::size_t i) { return {a[3 * i], a[3 * i + 1], a[3 * i + 2]}; }
inline void store3(double* a, std::size_t i, const Vec& v) {
  a[3 * i] = v(0);
  a[3 * i + 1] = v(1);
  a[3 * i + 2] = v(2);
}
constexpr double far_away = 1e20;      // LAMMPS's BIG for a missing wall
constexpr std::size_t chunk = 4096;    // particles per partial sum (independent of threads)

}  // namespace

WallKernel::WallKernel(const WallParams& walls, int threads)
    : walls_(walls), features_(features_of(walls.law)),
      threads_(threads > 0 ? threads : omp_get_max_threads()) {}

std::vector<ContactHistoryRecord> WallKernel::history() const {
  std::vector<ContactHistoryRecord> out;
  for (std::size_t i = 0; i < id_.size(); ++i) {
    if (!touching_[i]) continue;
    ContactHistoryRecord r;
    r.id_i = id_[i];
    r.id_j = 0;
    for (int c = 0; c < 3; ++c) {
      if (!xi_.empty()) r.xi[c] = xi_[3 * i + c];
      if (!xi_roll_.empty()) r.xi_roll[c] = xi_roll_[3 * i + c];
    }
    if (!xi_twist_.empty()) r.xi_twist = xi_twist_[i];
    out.push_back(r);
  }
  std::sort(out.begin(), out.end(),
            [](const ContactHistoryRecord& a, const ContactHistoryRecord& b) { return a.id_i < b.id_i; });
  return out;
}

void WallKernel::set_history(std::vector<ContactHistoryRecord> records) {
  pending_ = std::move(records);
  pending_set_ = true;
  id_.clear();  // forces a re-attachment at the next add
}

// Lays the springs out in the order of p: those of the previous order (or a checkpoint's) by id.
void WallKernel::reorder(const Particles& p) {
  std::vector<ContactHistoryRecord> carried = pending_set_ ? std::move(pending_) : history();
  pending_.clear();
  pending_set_ = false;
  const std::size_t n = p.size();
  id_ = p.id;
  touching_.assign(n, 0);
  xi_.assign(features_.tangential_history ? 3 * n : 0, 0.0);
  xi_roll_.assign(features_.rolling ? 3 * n : 0, 0.0);
  xi_twist_.assign(features_.twisting ? n : 0, 0.0);
  if (carried.empty()) return;
  std::sort(carried.begin(), carried.end(),
            [](const ContactHistoryRecord& a, const ContactHistoryRecord& b) { return a.id_i < b.id_i; });
  for (std::size_t i = 0; i < n; ++i) {
    auto it = std::lower_bound(carried.begin(), carried.end(), p.id[i],
                               [](const ContactHistoryRecord& r, std::int64_t id) { return r.id_i < id; });
    if (it == carried.end() || it->id_i != p.id[i]) continue;
    touching_[i] = 1;
    for (int c = 0; c < 3; ++c) {
      if (!xi_.empty()) xi_[3 * i + c] = it->xi[c];
      if (!xi_roll_.empty()) xi_roll_[3 * i + c] = it->xi_roll[c];
    }
    if (!xi_twist_.empty()) xi_twist_[i] = it->xi_twist;
  }
}

// The law of reference/walls.cpp, instantiated per feature set (equations and units there).
template <Tangential T, bool Rolling, Twisting Tw>
void WallKernel::forces(const Particles& p, const std::vector<double>& mass, double dt,
                        bool update_history, ContactForces& out) {
  const InteractionParams& law = walls_.law;
  const double z_lo = walls_.lower ? walls_.z_lower : -far_away;
  const double z_hi = walls_.upper ? walls_.z_upper : far_away;
  const long n = static_cast<long>(p.size());
  const long n_chunks = (n + static_cast<long>(chunk) - 1) / static_cast<long>(chunk);
  std::vector<Vec> chunk_force(n_chunks, Vec::Zero());
  std::vector<std::size_t> chunk_contacts(n_chunks, 0);
  std::vector<double> chunk_overlap(n_chunks, 0.0);
  const double* x = p.position.data();
  const double* v = p.velocity.data();
  const double* w = p.omega.data();
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (long k = 0; k < n_chunks; ++k) {
    Vec total = Vec::Zero();
    std::size_t contacts = 0;
    double overlap = 0;
    const long end = std::min(n, (k + 1) * static_cast<long>(chunk));
    for (long i = k * static_cast<long>(chunk); i < end; ++i) {
      const double z = x[3 * i + 2], R = p.radius[i];
      const double below = z - z_lo, above = z_hi - z;
      const double dz = below < above ? below : -above;
      if (dz * dz > R * R) {
        if (touching_[i]) {
          touching_[i] = 0;
          if constexpr (T == Tangential::linear_history) store3(xi_.data(), i, Vec::Zero());
          if constexpr (Rolling) store3(xi_roll_.data(), i, Vec::Zero());
          if constexpr (Tw != Twisting::none) xi_twist_[i] = 0;
        }
        continue;
      }
      touching_[i] = 1;
      const double r = std::abs(dz);
      const Vec nrm(0, 0, dz / r);
      const double delta = R - r;
      const double m_eff = mass[i];
      const Vec vi = load3(v, i);
      const double v_n = vi(2) * nrm(2);
      double eta_n = 0;
      switch (law.damping) {
        case Damping::velocity: eta_n = law.gamma_n; break;
        case Damping::mass_velocity: eta_n = law.gamma_n * m_eff; break;
        case Damping::viscoelastic: eta_n = law.gamma_n * m_eff * std::sqrt(R * delta); break;
        case Damping::coeff_restitution: eta_n = normal_gamma(law, m_eff); break;
      }
      double F_n = law.kn * delta - eta_n * v_n;
      if (law.limit_damping && F_n < 0) F_n = 0;
      const double F_ncrit = std::abs(F_n);
      Vec F = F_n * nrm;
      Vec tau = Vec::Zero();
      if constexpr (T != Tangential::none || Rolling || Tw != Twisting::none) {
        const Vec wi = load3(w, i);
        if constexpr (T != Tangential::none) {
          const Vec v_t = vi - v_n * nrm;
          const Vec v_tr = v_t - (R * wi).cross(nrm);
          const double eta_t = law.xgamma_t * eta_n;
          const double F_scrit = law.mu_s * F_ncrit;
          Vec F_t = Vec::Zero();
          if constexpr (T == Tangential::linear_history) {
            Vec xi = load3(xi_.data(), i);
            if (update_history) {
              rotate_into_tangent_plane(xi, nrm, law.kt, F_scrit);
              xi += v_tr * dt;
            }
            F_t = -law.kt * xi - eta_t * v_tr;
            const double F_t_mag = F_t.norm();
            if (F_t_mag > F_scrit) {
              if (xi.norm() != 0) {
                F_t *= F_scrit / F_t_mag;
                if (update_history) xi = -(F_t + eta_t * v_tr) / law.kt;
              } else {
                F_t.setZero();
              }
            }
            if (update_history) store3(xi_.data(), i, xi);
          } else {
            const double speed = v_tr.norm();
            if (speed > 0) F_t = -std::min(F_scrit, eta_t * speed) * v_tr / speed;
          }
          F += F_t;
          tau = -R * nrm.cross(F_t);
        }
        if constexpr (Rolling) {
          const Vec v_roll = R * wi.cross(nrm);
          Vec xi_r = load3(xi_roll_.data(), i);
          if (update_history) {
            rotate_into_tangent_plane(xi_r, nrm, law.k_roll, law.mu_roll * F_ncrit);
            xi_r += v_roll * dt;
          }
          Vec F_r = -law.k_roll * xi_r - law.gamma_roll * v_roll;
          const double F_r_mag = F_r.norm(), F_rcrit = law.mu_roll * F_ncrit;
          if (F_r_mag > F_rcrit) {
            if (xi_r.norm() != 0) {
              F_r *= F_rcrit / F_r_mag;
              if (update_history) xi_r = -(F_r + law.gamma_roll * v_roll) / law.k_roll;
            } else {
              F_r.setZero();
            }
          }
          if (update_history) store3(xi_roll_.data(), i, xi_r);
          tau += R * nrm.cross(F_r);
        }
        if constexpr (Tw != Twisting::none) {
          double k_tw = law.k_twist, g_tw = law.gamma_twist, mu_tw = law.mu_twist;
          if constexpr (Tw == Twisting::marshall) {
            const double a = std::sqrt(R * delta);  // contact radius
            k_tw = 0.5 * law.kt * a * a;
            g_tw = 0.5 * (law.xgamma_t * eta_n) * a * a;
            mu_tw = 2.0 / 3.0 * a * law.mu_s;
          }
          const double Omega = wi.dot(nrm);
          double xi_tw = xi_twist_[i];
          if (update_history) xi_tw += Omega * dt;
          double M = -k_tw * xi_tw - g_tw * Omega;
          const double M_crit = mu_tw * F_ncrit;
          if (std::abs(M) > M_crit) {
            const double sign = Omega > 0 ? 1.0 : (Omega < 0 ? -1.0 : 0.0);
            M = -M_crit * sign;
            if (update_history && k_tw > 0) xi_tw = -(M + g_tw * Omega) / k_tw;
          }
          if (update_history) xi_twist_[i] = xi_tw;
          tau += M * nrm;
        }
      }
      for (int c = 0; c < 3; ++c) {
        out.force[3 * i + c] += F(c);
        out.torque[3 * i + c] += tau(c);
      }
      total += F;
      ++contacts;
      overlap = std::max(overlap, delta / R);
    }
    chunk_force[k] = total;
    chunk_contacts[k] = contacts;
    chunk_overlap[k] = overlap;
  }
  for (long k = 0; k < n_chunks; ++k) {
    out.wall_force += chunk_force[k];
    out.n_wall_contacts += chunk_contacts[k];
    out.max_overlap_ratio = std::max(out.max_overlap_ratio, chunk_overlap[k]);
  }
}

void WallKernel::add(const Particles& p, const std::vector<double>& mass, double dt,
                     bool update_history, ContactForces& out) {
  if (pending_set_ || p.size() != id_.size() || !std::equal(p.id.begin(), p.id.end(), id_.begin()))
    reorder(p);
  auto with_twist = [&]<Tangential T, bool Rl>() {
    switch (walls_.law.twisting) {
      case Twisting::none: return forces<T, Rl, Twisting::none>(p, mass, dt, update_history, out);
      case Twisting::sds: return forces<T, Rl, Twisting::sds>(p, mass, dt, update_history, out);
      case Twisting::marshall: return forces<T, Rl, Twisting::marshall>(p, mass, dt, update_history, out);
    }
  };
  auto with_roll = [&]<Tangential T>() {
    if (walls_.law.rolling == Rolling::sds) with_twist.template operator()<T, true>();
    else with_twist.template operator()<T, false>();
  };
  switch (walls_.law.tangential) {
    case Tangential::none: with_roll.template operator()<Tangential::none>(); break;
    case Tangential::linear_history: with_roll.template operator()<Tangential::linear_history>(); break;
    case Tangential::linear_nohistory: with_roll.template operator()<Tangential::linear_nohistory>(); break;
  }
}

}  // namespace jampack::fast
