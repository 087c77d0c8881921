// The neighbour list of fast/contacts.hpp: building it (cells, slabs, the image shift of every
// pair, springs carried over by id), deciding when it is stale under a moving box, and the
// springs in and out. The forces over it: fast/contacts.cpp.
#include "fast/contacts.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "core/parallel_for.hpp"
#include "core/errors.hpp"

namespace jampack::fast {
namespace {

using Vec = Eigen::Vector3d;

inline Vec load3(const double* a, std::size_t i) { return {a[3 * i], a[3 * i + 1], a[3 * i + 2]}; }

int resolved_threads(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

}  // namespace

ContactKernel::ContactKernel(const InteractionParams& law, double skin, int threads, bool periodic_z)
    : law_(law),
      features_(features_of(law)),
      skin_(skin),
      threads_(resolved_threads(threads)),
      periodic_z_(periodic_z),
      near_skin_(0.25 * skin) {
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

bool ContactKernel::list_stale(const Box& box, const Particles& p) const {
  if (rebuild_requested_ || p.size() != built_id_.size()) return true;
  // A box deformed so far that the skin no longer covers the largest radius: rebuild.
  if (box.matrix() != built_H_ && !(effective_skin(box, built_H_, skin_) > 0)) return true;
  return !std::equal(p.id.begin(), p.id.end(), built_id_.begin());  // re-ordered
}

double ContactKernel::effective_skin(const Box& box, const Eigen::Matrix3d& H_then, double skin) const {
  if (box.matrix() == H_then) return skin;
  const Eigen::Matrix3d M = box.matrix() * H_then.inverse();
  const double s_min = Eigen::JacobiSVD<Eigen::Matrix3d>(M).singularValues().minCoeff();
  return s_min * (2 * built_r_max_ + skin) - 2 * built_r_max_;
}

double ContactKernel::max_displacement(const Box& box, const Particles& p, double* moved_since_near) const {
  const long n = static_cast<long>(p.size());
  const bool near = moved_since_near && near_valid_ && near_position_.size() == p.position.size();
  const double* x = p.position.data();
  const double* xb = built_position_.data();
  const double* xn = near ? near_position_.data() : nullptr;
  // A reference position carried into the current box is A x_ref + t with A = H H_then^-1 and
  // t = o - A o_then; an unchanged box uses x_ref itself (A = I exactly, the same bits as before).
  struct Carry {
    bool identity = true;
    double a[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {0, 0, 0};
  };
  auto carry = [&](const Eigen::Matrix3d& H_then, const Eigen::Vector3d& o_then) {
    Carry c;
    if (box.matrix() == H_then && box.origin() == o_then) return c;
    c.identity = false;
    const Eigen::Matrix3d A = box.matrix() * H_then.inverse();
    const Eigen::Vector3d t = box.origin() - A * o_then;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) c.a[3 * r + k] = A(r, k);
      c.t[r] = t(r);
    }
    return c;
  };
  const Carry cb = carry(built_H_, built_origin_);
  const Carry cn = near ? carry(near_H_, near_origin_) : Carry{};
  // Squared displacement per particle, the largest over all (one vectorised pass per case).
  auto squared = [](const double* a, const double* b, long i) {
    const double dx = a[3 * i] - b[3 * i], dy = a[3 * i + 1] - b[3 * i + 1],
                 dz = a[3 * i + 2] - b[3 * i + 2];
    return dx * dx + dy * dy + dz * dz;
  };
  auto squared_carried = [](const double* a, const double* b, const Carry& c, long i) {
    const double b0 = b[3 * i], b1 = b[3 * i + 1], b2 = b[3 * i + 2];
    const double dx = a[3 * i] - (c.a[0] * b0 + c.a[1] * b1 + c.a[2] * b2 + c.t[0]);
    const double dy = a[3 * i + 1] - (c.a[3] * b0 + c.a[4] * b1 + c.a[5] * b2 + c.t[1]);
    const double dz = a[3 * i + 2] - (c.a[6] * b0 + c.a[7] * b1 + c.a[8] * b2 + c.t[2]);
    return dx * dx + dy * dy + dz * dz;
  };
  double worst2 = 0, worst_near2 = 0;
  // (max is exact: the same bits in any order, on any team; one thread: no OpenMP region)
  const int team = pass_team(n, kernel_pass_min_particles, threads_);
  if (!cb.identity || !cn.identity) {
    if (team > 1) {
#pragma omp parallel for simd num_threads(team) reduction(max : worst2, worst_near2) schedule(static)
      for (long i = 0; i < n; ++i) {
        worst2 = std::max(worst2, squared_carried(x, xb, cb, i));
        if (near) worst_near2 = std::max(worst_near2, squared_carried(x, xn, cn, i));
      }
    } else {
#pragma omp simd reduction(max : worst2, worst_near2)
      for (long i = 0; i < n; ++i) {
        worst2 = std::max(worst2, squared_carried(x, xb, cb, i));
        if (near) worst_near2 = std::max(worst_near2, squared_carried(x, xn, cn, i));
      }
    }
  } else if (near) {
    if (team > 1) {
#pragma omp parallel for simd num_threads(team) reduction(max : worst2, worst_near2) schedule(static)
      for (long i = 0; i < n; ++i) {
        worst2 = std::max(worst2, squared(x, xb, i));
        worst_near2 = std::max(worst_near2, squared(x, xn, i));
      }
    } else {
#pragma omp simd reduction(max : worst2, worst_near2)
      for (long i = 0; i < n; ++i) {
        worst2 = std::max(worst2, squared(x, xb, i));
        worst_near2 = std::max(worst_near2, squared(x, xn, i));
      }
    }
  } else if (team > 1) {
#pragma omp parallel for simd num_threads(team) reduction(max : worst2) schedule(static)
    for (long i = 0; i < n; ++i) worst2 = std::max(worst2, squared(x, xb, i));
  } else {
#pragma omp simd reduction(max : worst2)
    for (long i = 0; i < n; ++i) worst2 = std::max(worst2, squared(x, xb, i));
  }
  if (moved_since_near) *moved_since_near = near ? std::sqrt(worst_near2) : INFINITY;
  return std::sqrt(worst2);
}

bool ContactKernel::needs_build(const Box& box, const Particles& p, double* moved_since_near) const {
  return list_stale(box, p) ||
         max_displacement(box, p, moved_since_near) > 0.5 * effective_skin(box, built_H_, skin_);
}

bool ContactKernel::will_rebuild(const Box& box, const Particles& p) const {
  BuildDecision d;
  d.moved_since_near = INFINITY;
  d.build = needs_build(box, p, &d.moved_since_near);
  d.valid = true;
  d.n = p.size();
  d.H = box.matrix();
  d.origin = box.origin();
  decision_ = d;
  return d.build;
}

void ContactKernel::build(const Box& current_box, const Particles& p) {
  // A list rebuilt from a checkpoint is built in the box of that build (a barostat has moved the
  // box since), so that cells, slabs, pair order and shifts are those of the uninterrupted run.
  const Box& box = reference_box_ ? *reference_box_ : current_box;
  if (!pending_set_) pending_ = touching_records();  // carry the old list's springs over by id
  pending_set_ = false;
  const std::size_t n = p.size();
  // The build's passes on the kernel's team (one thread up to kernel_pass_min_particles: one cheap
  // region a pass, once per build, not per step).
  const int team = pass_team(static_cast<long>(n), kernel_pass_min_particles, threads_);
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
  } else {
    // A dilute box (a random start at phi0 = 0.001: N = 1e6 in an 806-sigma cube would give 4e8
    // cells of r_list) gets at most about 4 cells per particle: cells wider than r_list keep
    // every pair within adjacent cells, so the list is the same set, found with less memory.
    const double cells = static_cast<double>(nc[0]) * nc[1] * nc[2], most = 4.0 * n + 64;
    if (cells > most) {
      const double shrink = std::cbrt(cells / most);
      for (int a = 0; a < 3; ++a) nc[a] = std::max(2, static_cast<int>(std::floor(nc[a] / shrink)));
    }
  }
  const std::size_t n_cells = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];

  // Wrapped fractional coordinates s and the integer offsets m with H^-1 (x - origin) = s + m
  // (along a non-periodic z: s = H^-1 (x - origin), m = 0).
  std::vector<double> s(3 * n);
  std::vector<std::int32_t> m(3 * n);
  std::vector<std::uint32_t> cell(n);
  // A position that is not finite, or so far from the cell that its image count leaves int32
  // (a trajectory that has blown up), is refused here: its cell index would be undefined.
  long outside = -1;
#pragma omp parallel for num_threads(team) schedule(static) reduction(max : outside)
  for (long i = 0; i < static_cast<long>(n); ++i) {
    const Vec f = Hinv * (load3(xb.data(), i) - box.origin());
    if (!(std::abs(f(0)) < 1e9 && std::abs(f(1)) < 1e9 && std::abs(f(2)) < 1e9)) {
      outside = std::max(outside, i);
      cell[i] = 0;
      continue;
    }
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
  if (outside >= 0)
    throw NumericalError(fmt::format(
        "fast contact kernel: a particle has a non-finite position or lies more than 1e9 cell "
        "lengths from the box (({}, {}, {}) at index {}): the trajectory has blown up (a time step beyond "
        "the stability limit of the lightest sphere or of a viscous stage, or forces out of the model's "
        "range); reduce dt",
        xb[3 * outside], xb[3 * outside + 1], xb[3 * outside + 2], outside));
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
#pragma omp parallel for num_threads(team) schedule(dynamic, 1)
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
#pragma omp parallel for num_threads(team) schedule(static)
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
  near_valid_ = false;
  built_H_ = H;
  built_origin_ = box.origin();
  built_r_max_ = r_max;
  built_position_ = xb;
  reference_positions_.clear();
  reference_box_.reset();
  built_id_ = p.id;
  uniform_radius_ = std::all_of(p.radius.begin(), p.radius.end(),
                                [R0 = p.radius.empty() ? 0.0 : p.radius[0]](double R) { return R == R0; });
  rebuild_requested_ = false;
  ++builds_;
}

}  // namespace jampack::fast
