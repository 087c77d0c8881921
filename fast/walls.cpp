#include "fast/walls.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/parallel_for.hpp"
#include "fast/contact_law.hpp"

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

// A sphere on a flat wall through the pair law of the fast kernel (fast/contact_law.hpp,
// contact_response; equations and units there) with the wall as body j at rest: R_eff = R,
// m_eff = m, lever R (fix wall/gran: the full radius), s = R w, dw = w. Instantiated per feature
// set; twin: reference/walls.cpp.
template <Tangential T, bool Rolling, Twisting Tw>
void WallKernel::forces(const Particles& p, const std::vector<double>& mass, double dt,
                        bool update_history, ContactForces& out) {
  const LawConstants c = law_constants(walls_.law, dt, update_history);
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
  parallel_for(n_chunks, pass_team(n, kernel_pass_min_particles, threads_), [&](long k) {
    Vec total = Vec::Zero();
    std::size_t contacts = 0;
    double overlap = 0;
    const long end = std::min(n, (k + 1) * static_cast<long>(chunk));
    for (long i = k * static_cast<long>(chunk); i < end; ++i) {
      const double z = x[3 * i + 2], R = p.radius[i];
      // Signed distance from the nearer wall (positive above a floor, negative below a ceiling).
      const double below = z - z_lo, above = z_hi - z;
      const double dz = below < above ? below : -above;
      if (dz * dz > R * R) {
        if (touching_[i]) {  // the contact opened: springs to zero
          touching_[i] = 0;
          if constexpr (T == Tangential::linear_history) store3(xi_.data(), i, Vec::Zero());
          if constexpr (Rolling) store3(xi_roll_.data(), i, Vec::Zero());
          if constexpr (Tw != Twisting::none) xi_twist_[i] = 0;
        }
        continue;
      }
      touching_[i] = 1;
      const double r = std::abs(dz);
      ContactKinematics kin{};
      kin.nz = dz / r;
      kin.delta = R - r;
      kin.R_eff = R;
      kin.m_eff = mass[i];
      kin.lever_i = R;
      kin.vx = v[3 * i], kin.vy = v[3 * i + 1], kin.vz = v[3 * i + 2];
      if constexpr (T != Tangential::none || Rolling || Tw != Twisting::none) {
        kin.sx = R * w[3 * i], kin.sy = R * w[3 * i + 1], kin.sz = R * w[3 * i + 2];
        kin.dwx = w[3 * i], kin.dwy = w[3 * i + 1], kin.dwz = w[3 * i + 2];
      }
      ContactSprings spring;
      load_springs<T, Rolling, Tw>(xi_.data(), xi_roll_.data(), xi_twist_.data(), i, spring);
      const ContactResponse f = contact_response<T, Rolling, Tw>(c, kin, spring);
      if (update_history) {
        if constexpr (T == Tangential::linear_history) store3(xi_.data(), i, Vec(spring.ex, spring.ey, spring.ez));
        if constexpr (Rolling) store3(xi_roll_.data(), i, Vec(spring.rx, spring.ry, spring.rz));
        if constexpr (Tw != Twisting::none) xi_twist_[i] = spring.twist;
      }
      const Vec F(f.Fx, f.Fy, f.Fz);
      out.force[3 * i] += f.Fx;
      out.force[3 * i + 1] += f.Fy;
      out.force[3 * i + 2] += f.Fz;
      out.torque[3 * i] += f.Tix;
      out.torque[3 * i + 1] += f.Tiy;
      out.torque[3 * i + 2] += f.Tiz;
      total += F;
      ++contacts;
      overlap = std::max(overlap, kin.delta / R);
    }
    chunk_force[k] = total;
    chunk_contacts[k] = contacts;
    chunk_overlap[k] = overlap;
  });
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
  dispatch_features(walls_.law, [&]<Tangential T, bool Rl, Twisting Tw>() {
    forces<T, Rl, Tw>(p, mass, dt, update_history, out);
  });
}

}  // namespace jampack::fast
