#include "fast/contacts.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "core/errors.hpp"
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

// What each slab sums apart (virial, contact count, largest overlap), and the two parity phases
// that run the slabs: slabs of one parity write disjoint particles, so they run in parallel; the
// per-slab sums are then added in slab order, the same for any thread count.
struct SlabSums {
  explicit SlabSums(int K) : virial(K, Eigen::Matrix3d::Zero()), contacts(K, 0), overlap(K, 0.0) {}
  std::vector<Eigen::Matrix3d> virial;
  std::vector<std::size_t> contacts;
  std::vector<double> overlap;
  void add_to(ContactForces& out) const {
    for (std::size_t k = 0; k < virial.size(); ++k) {
      out.virial += virial[k];
      out.n_contacts += contacts[k];
      out.max_overlap_ratio = std::max(out.max_overlap_ratio, overlap[k]);
    }
  }
};

template <class Slab>
void run_parity_phases(int K, int threads, Slab&& slab) {
  for (int parity = 0; parity < 2; ++parity) {
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int k = parity; k < K; k += 2) slab(k);
    if (K == 1) break;
  }
}

int resolved_threads(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

}  // namespace

ContactKernel::ContactKernel(const InteractionParams& law, double skin, int threads, bool periodic_z)
    : law_(law),
      features_(features_of(law)),
      skin_(skin),
      threads_(resolved_threads(threads)),
      periodic_z_(periodic_z) {
  if (!(skin > 0) || !std::isfinite(skin))
    throw InputError(fmt::format("neighbour-list skin = {} must be a positive length", skin));
}

std::vector<HistoryRecord> ContactKernel::touching_records() const {
  std::vector<HistoryRecord> out;
  out.reserve(static_cast<std::size_t>(std::count(touching_.begin(), touching_.end(), 1)));
  for (std::size_t q = 0; q < pair_i_.size(); ++q) {
    if (!touching_[q]) continue;
    HistoryRecord r;
    r.id_i = built_id_[pair_i_[q]];
    r.id_j = built_id_[pair_j_[q]];
    for (int c = 0; c < 3; ++c) {
      if (!xi_.empty()) r.xi[c] = xi_[3 * q + c];
      if (!xi_roll_.empty()) r.xi_roll[c] = xi_roll_[3 * q + c];
    }
    if (!xi_twist_.empty()) r.xi_twist = xi_twist_[q];
    out.push_back(r);
  }
  return out;
}

std::vector<HistoryRecord> ContactKernel::history() const {
  std::vector<HistoryRecord> out = touching_records();
  std::sort(out.begin(), out.end(), [](const HistoryRecord& a, const HistoryRecord& b) {
    return a.id_i != b.id_i ? a.id_i < b.id_i : a.id_j < b.id_j;
  });
  return out;
}

void ContactKernel::set_history(std::vector<HistoryRecord> records) {
  for (auto& r : records)
    if (r.id_i > r.id_j) {
      // Stored from the smaller id's side: the springs of (j, i) are minus those of (i, j).
      std::swap(r.id_i, r.id_j);
      for (int c = 0; c < 3; ++c) {
        r.xi[c] = -r.xi[c];
        r.xi_roll[c] = -r.xi_roll[c];
      }
      r.xi_twist = -r.xi_twist;
    }
  pending_ = std::move(records);
  pending_set_ = true;
  rebuild_requested_ = true;
}

bool ContactKernel::needs_build(const Box& box, const Particles& p) const {
  if (rebuild_requested_ || p.size() != built_id_.size() || box.matrix() != built_H_) return true;
  if (!std::equal(p.id.begin(), p.id.end(), built_id_.begin())) return true;  // re-ordered
  const long n = static_cast<long>(p.size());
  const double limit2 = 0.25 * skin_ * skin_;
  double worst2 = 0;
#pragma omp parallel for num_threads(threads_) reduction(max : worst2) schedule(static)
  for (long i = 0; i < n; ++i) {
    double d2 = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = p.position[3 * i + c] - built_position_[3 * i + c];
      d2 += d * d;
    }
    worst2 = std::max(worst2, d2);
  }
  return worst2 > limit2;
}

void ContactKernel::build(const Box& box, const Particles& p) {
  if (!pending_set_) pending_ = touching_records();  // carry the old list's springs over by id
  pending_set_ = false;
  const std::size_t n = p.size();
  if (n >= std::numeric_limits<std::uint32_t>::max())
    throw ResourceError(fmt::format("{} particles exceed the contact list's 32-bit indices", n));
  // Positions that define the list: the current ones, or those of the build a checkpoint recorded.
  if (!reference_positions_.empty() && reference_positions_.size() != 3 * n)
    throw InputError(fmt::format("neighbour-list reference positions: {} values for {} particles",
                                 reference_positions_.size(), n));
  const std::vector<double>& xb = reference_positions_.empty() ? p.position : reference_positions_;
  double r_max = 0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const double r_list = 2 * r_max + skin_;
  const Vec widths = box.perpendicular_widths();
  const int periodic_axes = periodic_z_ ? 3 : 2;
  for (int a = 0; a < periodic_axes; ++a)
    if (widths(a) < 2 * r_list)
      throw InputError(fmt::format(
          "box too small for the contact list: perpendicular width {} = {:.6g} is less than twice "
          "the list cutoff 2 R_max + skin = {:.6g}; replicate the configuration or reduce the skin",
          "abc"[a], widths(a), r_list));
  const Eigen::Matrix3d& H = box.matrix();
  const Eigen::Matrix3d& Hinv = box.inverse();
  // Along a non-periodic z the layers span the particles' fractional z range [z_min, z_max].
  double s_z_min = 0, s_z_span = 1;
  if (!periodic_z_ && n > 0) {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
      const double sz = (Hinv.row(2) * (load3(xb.data(), i) - box.origin()))(0);
      lo = std::min(lo, sz);
      hi = std::max(hi, sz);
    }
    s_z_min = lo;
    s_z_span = hi - lo;
  }
  int nc[3];
  for (int a = 0; a < 2; ++a) nc[a] = std::max(2, static_cast<int>(std::floor(widths(a) / r_list)));
  nc[2] = periodic_z_ ? std::max(2, static_cast<int>(std::floor(widths(2) / r_list)))
                      : std::max(1, static_cast<int>(std::min(
                                        1e9, std::floor(s_z_span * widths(2) / r_list))));
  if (!periodic_z_) {
    // A sphere thrown far above an open bed must not make a cell grid of its height: at most
    // about 4 cells per particle (thicker layers stay correct, cells only need >= r_list).
    const double per_layer = static_cast<double>(nc[0]) * nc[1];
    nc[2] = std::max(1, std::min(nc[2], static_cast<int>((4.0 * n + 64) / per_layer) + 1));
  }
  const std::size_t n_cells = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];

  // Wrapped fractional coordinates s and the integer offsets m with H^-1 (x - origin) = s + m
  // (along a non-periodic z: s = H^-1 (x - origin), m = 0).
  std::vector<double> s(3 * n);
  std::vector<std::int32_t> m(3 * n);
  std::vector<std::uint32_t> cell(n);
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (long i = 0; i < static_cast<long>(n); ++i) {
    const Vec f = Hinv * (load3(xb.data(), i) - box.origin());
    int c[3];
    for (int a = 0; a < 3; ++a) {
      if (a == 2 && !periodic_z_) {
        s[3 * i + 2] = f(2);
        m[3 * i + 2] = 0;
        const double u = s_z_span > 0 ? (f(2) - s_z_min) / s_z_span : 0.0;
        c[2] = std::clamp(static_cast<int>(u * nc[2]), 0, nc[2] - 1);
        continue;
      }
      double fl = std::floor(f(a));
      double w = f(a) - fl;
      if (w >= 1.0) {  // f just below an integer: rounds up to 1
        w = 0.0;
        fl += 1.0;
      }
      s[3 * i + a] = w;
      m[3 * i + a] = static_cast<std::int32_t>(fl);
      c[a] = std::min(nc[a] - 1, static_cast<int>(w * nc[a]));
    }
    cell[i] = static_cast<std::uint32_t>((static_cast<std::size_t>(c[2]) * nc[1] + c[1]) * nc[0] + c[0]);
  }
  // Particles by cell (stable counting sort).
  std::vector<std::size_t> cell_begin(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_begin[cell[i] + 1];
  for (std::size_t c = 0; c < n_cells; ++c) cell_begin[c + 1] += cell_begin[c];
  std::vector<std::uint32_t> members(n);
  {
    std::vector<std::size_t> cursor(cell_begin.begin(), cell_begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[cursor[cell[i]]++] = static_cast<std::uint32_t>(i);
  }
  // Slabs: groups of cell layers along the third axis, an even number K of them (or one); along a
  // non-periodic z every layer is a slab.
  const int layers = nc[2];
  int K = layers % 2 && periodic_z_ ? layers - 1 : layers;
  if (K < 2) K = 1;
  std::vector<int> slab_of_layer(layers);
  for (int k = 0; k < K; ++k)
    for (int l = k * layers / K; l < (k + 1) * layers / K; ++l) slab_of_layer[l] = k;
  // Neighbour cell coordinates along each axis: c-1, c, c+1 modulo nc, without repeats (nc = 2);
  // along a non-periodic axis those inside [0, nc).
  auto neighbours = [](int c, int n_axis, int* out, bool periodic = true) {
    int count = 0;
    for (int d = -1; d <= 1; ++d) {
      if (!periodic && (c + d < 0 || c + d >= n_axis)) continue;
      const int v = ((c + d) % n_axis + n_axis) % n_axis;
      bool seen = false;
      for (int k = 0; k < count; ++k) seen = seen || out[k] == v;
      if (!seen) out[count++] = v;
    }
    return count;
  };
  // The slab owning a pair of slabs sa, sb (equal or adjacent): the one whose successor is the
  // other; with two slabs, slab 0.
  const bool periodic_z = periodic_z_;
  auto owner = [K, periodic_z](int sa, int sb) {
    if (sa == sb) return sa;
    if (K == 2 || !periodic_z) return std::min(sa, sb);
    return (sa + 1) % K == sb ? sa : sb;
  };

  struct SlabPairs {
    std::vector<std::uint32_t> i, j;
    std::vector<std::int16_t> shift;
  };
  std::vector<SlabPairs> slab_pairs(K);
  std::atomic<bool> shift_overflow{false};  // set by any thread that meets a too-large shift
  const double* R = p.radius.data();
  const std::int64_t* id = p.id.data();
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int k = 0; k < K; ++k) {
    SlabPairs& out = slab_pairs[k];
    int nz[3], ny[3], nx[3];
    for (int l = k * layers / K; l < (k + 1) * layers / K; ++l)
      for (int cy = 0; cy < nc[1]; ++cy)
        for (int cx = 0; cx < nc[0]; ++cx) {
          const std::size_t c = (static_cast<std::size_t>(l) * nc[1] + cy) * nc[0] + cx;
          const int kz = neighbours(l, nc[2], nz, periodic_z), ky = neighbours(cy, nc[1], ny),
                    kx = neighbours(cx, nc[0], nx);
          for (std::size_t ia = cell_begin[c]; ia < cell_begin[c + 1]; ++ia) {
            const std::uint32_t a = members[ia];
            for (int iz = 0; iz < kz; ++iz) {
              const int sb_slab = slab_of_layer[nz[iz]];
              if (owner(k, sb_slab) != k) continue;
              for (int iy = 0; iy < ky; ++iy)
                for (int ix = 0; ix < kx; ++ix) {
                  const std::size_t cb = (static_cast<std::size_t>(nz[iz]) * nc[1] + ny[iy]) * nc[0] + nx[ix];
                  for (std::size_t ib = cell_begin[cb]; ib < cell_begin[cb + 1]; ++ib) {
                    const std::uint32_t b = members[ib];
                    if (b == a || (sb_slab == k && b < a)) continue;
                    // Minimum image from the rounded fractional difference (w >= 2 r_list).
                    Vec ds;
                    int shift[3];
                    for (int d = 0; d < 3; ++d) {
                      const double diff = s[3 * a + d] - s[3 * b + d];
                      const double nearest = d < 2 || periodic_z ? std::round(diff) : 0.0;
                      ds(d) = diff - nearest;
                      // x_a - x_b + H shift = H ds
                      shift[d] = static_cast<int>(-nearest) - (m[3 * a + d] - m[3 * b + d]);
                    }
                    const Vec dr = H * ds;
                    const double cut = R[a] + R[b] + skin_;
                    if (dr.squaredNorm() >= cut * cut) continue;
                    const bool a_first = id[a] < id[b];
                    out.i.push_back(a_first ? a : b);
                    out.j.push_back(a_first ? b : a);
                    for (int d = 0; d < 3; ++d) {
                      const int n_d = a_first ? shift[d] : -shift[d];
                      if (n_d > 32767 || n_d < -32767) shift_overflow.store(true, std::memory_order_relaxed);
                      out.shift.push_back(static_cast<std::int16_t>(n_d));
                    }
                  }
                }
            }
          }
        }
  }
  if (shift_overflow.load())
    throw NumericalError(
        "a particle lies more than 32767 box lengths from the cell: the contact list stores image "
        "shifts as 16-bit integers; wrap the positions into the box");
  slab_begin_.assign(K + 1, 0);
  for (int k = 0; k < K; ++k) slab_begin_[k + 1] = slab_begin_[k] + slab_pairs[k].i.size();
  const std::size_t n_pairs = slab_begin_[K];
  pair_i_.resize(n_pairs);
  pair_j_.resize(n_pairs);
  pair_shift_.resize(3 * n_pairs);
  for (int k = 0; k < K; ++k) {
    std::copy(slab_pairs[k].i.begin(), slab_pairs[k].i.end(), pair_i_.begin() + slab_begin_[k]);
    std::copy(slab_pairs[k].j.begin(), slab_pairs[k].j.end(), pair_j_.begin() + slab_begin_[k]);
    std::copy(slab_pairs[k].shift.begin(), slab_pairs[k].shift.end(),
              pair_shift_.begin() + 3 * slab_begin_[k]);
    slab_pairs[k] = SlabPairs{};  // free as we go: lowers the build's peak memory
  }
  touching_.assign(n_pairs, 0);
  xi_.assign(features_.tangential_history ? 3 * n_pairs : 0, 0.0);
  xi_roll_.assign(features_.rolling ? 3 * n_pairs : 0, 0.0);
  xi_twist_.assign(features_.twisting ? n_pairs : 0, 0.0);

  // Attach the carried springs: records bucketed by the index of their first particle.
  if (!pending_.empty()) {
    std::vector<std::pair<std::int64_t, std::uint32_t>> index_of(n);
    for (std::size_t i = 0; i < n; ++i) index_of[i] = {id[i], static_cast<std::uint32_t>(i)};
    std::sort(index_of.begin(), index_of.end());
    auto find_index = [&](std::int64_t want) -> long {
      auto it = std::lower_bound(index_of.begin(), index_of.end(), std::make_pair(want, std::uint32_t{0}));
      return it != index_of.end() && it->first == want ? static_cast<long>(it->second) : -1;
    };
    std::vector<std::size_t> rec_begin(n + 1, 0);
    std::vector<long> rec_owner(pending_.size());
    for (std::size_t r = 0; r < pending_.size(); ++r) {
      rec_owner[r] = find_index(pending_[r].id_i);
      if (rec_owner[r] >= 0) ++rec_begin[rec_owner[r] + 1];
    }
    for (std::size_t i = 0; i < n; ++i) rec_begin[i + 1] += rec_begin[i];
    std::vector<std::size_t> rec(rec_begin[n]);
    {
      std::vector<std::size_t> cursor(rec_begin.begin(), rec_begin.end() - 1);
      for (std::size_t r = 0; r < pending_.size(); ++r)
        if (rec_owner[r] >= 0) rec[cursor[rec_owner[r]]++] = r;
    }
#pragma omp parallel for num_threads(threads_) schedule(static)
    for (long q = 0; q < static_cast<long>(n_pairs); ++q) {
      const std::uint32_t i = pair_i_[q];
      const std::int64_t id_j = id[pair_j_[q]];
      for (std::size_t k = rec_begin[i]; k < rec_begin[i + 1]; ++k) {
        const HistoryRecord& h = pending_[rec[k]];
        if (h.id_j != id_j) continue;
        for (int c = 0; c < 3; ++c) {
          if (!xi_.empty()) xi_[3 * q + c] = h.xi[c];
          if (!xi_roll_.empty()) xi_roll_[3 * q + c] = h.xi_roll[c];
        }
        if (!xi_twist_.empty()) xi_twist_[q] = h.xi_twist;
        touching_[q] = 1;
        break;
      }
    }
  }
  pending_.clear();
  built_H_ = H;
  built_position_ = xb;
  reference_positions_.clear();
  built_id_ = p.id;
  rebuild_requested_ = false;
  ++builds_;
}

// The pair law of reference/contacts.cpp, instantiated per feature set so that disabled slots
// cost nothing (no branches, no history arrays). Equations and units: see there.
template <Tangential T, bool Rolling, Twisting Tw>
void ContactKernel::pair_forces(const Box& box, const Particles& p, const std::vector<double>& mass,
                                double dt, bool update_history, ContactForces& out) {
  constexpr bool has_torque = T != Tangential::none || Rolling || Tw != Twisting::none;
  const double* x = p.position.data();
  const double* v = p.velocity.data();
  const double* w = p.omega.data();
  const double* R = p.radius.data();
  const double* m = mass.data();
  double* F_out = out.force.data();
  double* T_out = out.torque.data();
  int* Z_out = out.contacts.data();
  double* PV = per_particle_virial_ ? out.particle_virial.data() : nullptr;
  const int K = static_cast<int>(slab_begin_.size()) - 1;
  SlabSums sums(K);
  const InteractionParams& law = law_;
  const Eigen::Matrix3d H = box.matrix();

  auto slab = [&](int k) {
    Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();
    std::size_t contacts = 0;
    double overlap = 0;
    for (std::size_t q = slab_begin_[k]; q < slab_begin_[k + 1]; ++q) {
      const std::uint32_t i = pair_i_[q], j = pair_j_[q];
      const std::int16_t* n_img = &pair_shift_[3 * q];
      const Vec r_ij = load3(x, i) - load3(x, j) + H * Vec(n_img[0], n_img[1], n_img[2]);  // + H n
      const double Ri = R[i], Rj = R[j];
      const double r2 = r_ij.squaredNorm(), touch = Ri + Rj;
      // Separated: r^2 clearly above (R_i + R_j)^2 (no sqrt), or, near the edge, the reference's
      // exact test !(r < R_i + R_j) so that both kernels find the same contacts.
      const bool apart = r2 > touch * touch * (1 + 8 * std::numeric_limits<double>::epsilon());
      const double r = apart ? 0.0 : std::sqrt(r2);
      if (apart || !(r < touch)) {
        if (touching_[q]) {
          touching_[q] = 0;
          if constexpr (T == Tangential::linear_history) store3(xi_.data(), q, Vec::Zero());
          if constexpr (Rolling) store3(xi_roll_.data(), q, Vec::Zero());
          if constexpr (Tw != Twisting::none) xi_twist_[q] = 0;
        }
        continue;
      }
      touching_[q] = 1;
      const Vec nrm = r_ij / r;
      const double delta = Ri + Rj - r;
      const double R_eff = Ri * Rj / (Ri + Rj);
      const double m_eff = m[i] * m[j] / (m[i] + m[j]);
      const Vec v_r = load3(v, i) - load3(v, j);
      const double v_n = v_r.dot(nrm);

      double eta_n = 0;
      switch (law.damping) {
        case Damping::velocity: eta_n = law.gamma_n; break;
        case Damping::mass_velocity: eta_n = law.gamma_n * m_eff; break;
        case Damping::viscoelastic: eta_n = law.gamma_n * m_eff * std::sqrt(R_eff * delta); break;
        case Damping::coeff_restitution: eta_n = normal_gamma(law, m_eff); break;
      }
      double F_n = law.kn * delta - eta_n * v_n;
      if (law.limit_damping && F_n < 0) F_n = 0;
      const double F_ncrit = std::abs(F_n);
      Vec F = F_n * nrm;
      Vec tau_i = Vec::Zero(), tau_j = Vec::Zero();

      if constexpr (has_torque) {
        const Vec wi = load3(w, i), wj = load3(w, j);
        if constexpr (T != Tangential::none) {
          const Vec v_t = v_r - v_n * nrm;
          const Vec v_tr = v_t - (Ri * wi + Rj * wj).cross(nrm);
          const double eta_t = law.xgamma_t * eta_n;
          const double F_scrit = law.mu_s * F_ncrit;
          Vec F_t = Vec::Zero();
          if constexpr (T == Tangential::linear_history) {
            Vec xi = load3(xi_.data(), q);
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
            if (update_history) store3(xi_.data(), q, xi);
          } else {
            const double speed = v_tr.norm();
            if (speed > 0) F_t = -std::min(F_scrit, eta_t * speed) * v_tr / speed;
          }
          F += F_t;
          const Vec tau_t = -nrm.cross(F_t);
          tau_i = (Ri - 0.5 * delta) * tau_t;
          tau_j = (Rj - 0.5 * delta) * tau_t;
        }
        if constexpr (Rolling) {
          const Vec v_roll = R_eff * (wi - wj).cross(nrm);
          Vec xi_r = load3(xi_roll_.data(), q);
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
          if (update_history) store3(xi_roll_.data(), q, xi_r);
          const Vec tau_r = R_eff * nrm.cross(F_r);
          tau_i += tau_r;
          tau_j -= tau_r;
        }
        if constexpr (Tw != Twisting::none) {
          double k_tw = law.k_twist, g_tw = law.gamma_twist, mu_tw = law.mu_twist;
          if constexpr (Tw == Twisting::marshall) {
            const double a = std::sqrt(R_eff * delta);  // contact radius
            k_tw = 0.5 * law.kt * a * a;
            g_tw = 0.5 * (law.xgamma_t * eta_n) * a * a;
            mu_tw = 2.0 / 3.0 * a * law.mu_s;
          }
          const double Omega = (wi - wj).dot(nrm);
          double xi_tw = xi_twist_[q];
          if (update_history) xi_tw += Omega * dt;
          double M = -k_tw * xi_tw - g_tw * Omega;
          const double M_crit = mu_tw * F_ncrit;
          if (std::abs(M) > M_crit) {
            const double sign = Omega > 0 ? 1.0 : (Omega < 0 ? -1.0 : 0.0);
            M = -M_crit * sign;
            if (update_history && k_tw > 0) xi_tw = -(M + g_tw * Omega) / k_tw;
          }
          if (update_history) xi_twist_[q] = xi_tw;
          tau_i += M * nrm;
          tau_j -= M * nrm;
        }
      }

      for (int c = 0; c < 3; ++c) {
        F_out[3 * i + c] += F(c);
        F_out[3 * j + c] -= F(c);
        if constexpr (has_torque) {
          T_out[3 * i + c] += tau_i(c);
          T_out[3 * j + c] += tau_j(c);
        }
      }
      const Eigen::Matrix3d W = r_ij * F.transpose();
      virial += W;
      if (PV)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            PV[9 * i + 3 * a + b] += 0.5 * W(a, b);
            PV[9 * j + 3 * a + b] += 0.5 * W(a, b);
          }
      ++Z_out[i];
      ++Z_out[j];
      ++contacts;
      overlap = std::max(overlap, delta / std::min(Ri, Rj));
    }
    sums.virial[k] = virial;
    sums.contacts[k] = contacts;
    sums.overlap[k] = overlap;
  };
  run_parity_phases(K, threads_, slab);
  sums.add_to(out);
}


void ContactKernel::compute(const Box& box, const Particles& p, const std::vector<double>& mass,
                            double dt, bool update_history, ContactForces& out) {
  const std::size_t n = p.size();
  if (p.radius.size() != n || p.velocity.size() != 3 * n || p.omega.size() != 3 * n ||
      mass.size() != n)
    throw InputError("the fast contact kernel needs radius, velocity, omega and mass for every particle");
  if (needs_build(box, p)) {
    const bool from_reference = !reference_positions_.empty();
    build(box, p);
    // A list rebuilt from a checkpoint's reference positions: if the uninterrupted run would
    // have rebuilt from the current positions at this very call, do so too.
    if (from_reference && needs_build(box, p)) build(box, p);
  }
  out.force.resize(3 * n);
  out.torque.resize(3 * n);
  out.contacts.resize(n);
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (long i = 0; i < static_cast<long>(n); ++i) {
    for (int c = 0; c < 3; ++c) out.force[3 * i + c] = out.torque[3 * i + c] = 0.0;
    out.contacts[i] = 0;
  }
  if (per_particle_virial_)
    out.particle_virial.assign(9 * n, 0.0);
  else
    out.particle_virial.clear();
  out.virial.setZero();
  out.n_contacts = 0;
  out.max_overlap_ratio = 0;
  // The one runtime -> compile-time dispatch on the feature set.
  auto with_twist = [&]<Tangential T, bool Rl>() {
    switch (law_.twisting) {
      case Twisting::none:
        return pair_forces<T, Rl, Twisting::none>(box, p, mass, dt, update_history, out);
      case Twisting::sds: return pair_forces<T, Rl, Twisting::sds>(box, p, mass, dt, update_history, out);
      case Twisting::marshall: return pair_forces<T, Rl, Twisting::marshall>(box, p, mass, dt, update_history, out);
    }
  };
  auto with_roll = [&]<Tangential T>() {
    if (law_.rolling == Rolling::sds) with_twist.template operator()<T, true>();
    else with_twist.template operator()<T, false>();
  };
  switch (law_.tangential) {
    case Tangential::none: with_roll.template operator()<Tangential::none>(); break;
    case Tangential::linear_history: with_roll.template operator()<Tangential::linear_history>(); break;
    case Tangential::linear_nohistory: with_roll.template operator()<Tangential::linear_nohistory>(); break;
  }
}

}  // namespace jampack::fast
