// The forces of fast/contacts.hpp over its neighbour list (fast/contact_list.cpp): the pair law
// per slab in three passes, the slabs of one parity in parallel, every sum in a fixed order.
#include "fast/contacts.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel_for.hpp"
#include "core/errors.hpp"
#include "fast/contact_law.hpp"

namespace jampack::fast {
namespace {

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

// The slabs of one parity at a time (neighbouring slabs write to the same particles); on one
// thread in the same order, so the sums are the same bits for any team.
template <class Slab>
void run_parity_phases(int K, int team, Slab&& slab) {
  for (int parity = 0; parity < 2; ++parity) {
    if (team > 1) {
#pragma omp parallel for num_threads(team) schedule(static)
      for (int k = parity; k < K; k += 2) slab(k);
    } else {
      for (int k = parity; k < K; k += 2) slab(k);
    }
    if (K == 1) break;
  }
}

}  // namespace

// The pair law of reference/contacts.cpp, instantiated per feature set so that disabled slots
// cost nothing (no branches, no history arrays). Per slab, three passes: (A) the list entries,
// in order: the touching test (the reference's exact !(r < R_i + R_j) near the edge, so both
// kernels find the same contacts), springs of entries that stopped touching set to zero, the
// touching ones gathered into a ContactBatch; (B) the law on the batch, vectorised
// (fast/contact_law.hpp; equations and units there); (C) forces, torques, virial and contact
// numbers added in list order, the same for any thread count. The three passes run per chunk of
// ContactBatch::capacity touching contacts (the batch stays in L1/L2 between them; a slab's whole
// batch is a few MB at 256k particles), and every sum continues across the chunks. The chunks are
// cut by touching contacts, not by scanned entries, so that a step through the near list forms the
// same batches as a full scan (the law's vector loop may round a contact's last bits differently
// in its remainder lanes, so the batches must not depend on which list was scanned).
template <Tangential T, bool Rolling, Twisting Tw, bool Uniform, bool Sheared>
void ContactKernel::pair_forces(const Box& box, const Particles& p, const std::vector<double>& mass,
                                double dt, bool update_history, ContactForces& out) {
  constexpr bool has_torque = T != Tangential::none || Rolling || Tw != Twisting::none;
  const double* x = p.position.data();
  const double* R = p.radius.data();
  double* F_out = out.force.data();
  double* T_out = out.torque.data();
  int* Z_out = out.contacts.data();
  double* PV = per_particle_virial_ ? out.particle_virial.data() : nullptr;
  const int K = static_cast<int>(slab_begin_.size()) - 1;
  SlabSums sums(K);
  const Eigen::Matrix3d H = box.matrix();
  const LawInputs inputs{p.velocity.data(), p.omega.data(), R, mass.data(),
                         xi_.data(), xi_roll_.data(), xi_twist_.data()};
  batches_.resize(threads_);
  // The near list serves this step if no entry left out of it can have closed (see contacts.hpp;
  // the factor 0.999 covers rounding in the displacements); otherwise this step scans the whole
  // list and makes a new one.
  const bool use_near =
      near_valid_ && 2 * moved_since_near_ < 0.999 * effective_skin(box, near_H_, near_skin_);
  const bool make_near = !use_near && near_skin_ > 0;
  near_steps_ += use_near;
  near_.resize(K);  // (a full scan overwrites each slab's near list in place)
  const double near_skin = near_skin_;

  const int team = pass_team(static_cast<long>(p.size()), kernel_pass_min_particles, threads_);
  auto slab = [&](int k) {
    ContactBatch& b = batches_[team > 1 ? omp_get_thread_num() : 0];
    // Raw pointers in locals: the stores below (touching_ is uint8_t, which may alias anything)
    // would otherwise make the compiler reload every vector's data pointer per entry.
    const std::uint32_t *const pi = pair_i_.data(), *const pj = pair_j_.data();
    const std::int16_t* const shift = pair_shift_.data();
    std::uint8_t* const was_touching = touching_.data();
    double *const xi = xi_.data(), *const xi_roll = xi_roll_.data(), *const xi_twist = xi_twist_.data();
    const double* const xs = x;
    const double* const Rs = R;
    const double touch_uniform = Uniform ? Rs[0] + Rs[0] : 0.0;
    const double H00 = H(0, 0), H01 = H(0, 1), H02 = H(0, 2), H11 = H(1, 1), H12 = H(1, 2),
                 H22 = H(2, 2);  // upper triangular (LAMMPS convention)
    // The box velocity (upper triangular as H): the image of j moves at v_j - H_dot n.
    [[maybe_unused]] const double D00 = box_rate_(0, 0), D01 = box_rate_(0, 1), D02 = box_rate_(0, 2),
                 D11 = box_rate_(1, 1), D12 = box_rate_(1, 2), D22 = box_rate_(2, 2);
    constexpr double eps8 = 8 * std::numeric_limits<double>::epsilon();
    // The entries to scan: the slab's near list, or all of the slab's entries (then the near list
    // is made on the way).
    const std::size_t q_begin = slab_begin_[k], q_end = slab_begin_[k + 1];
    std::vector<std::uint32_t>& near = near_[k];
    const std::size_t n_scan = use_near ? near.size() : q_end - q_begin;
    if (make_near) near.resize(n_scan);
    std::uint32_t* const near_q = near.data();
    std::size_t n_near = 0;
    // Pass A over entries e, e+1, ... until the batch is full or the entries end: the touching
    // ones into the batch, in list order. One instance per list (near or full) and per whether the
    // near list is made on the way, so that the loop carries no select on either. Returns the next
    // entry.
    auto scan = [&]<bool UseNear, bool MakeNear>(std::size_t e) {
      std::size_t count = 0;
      for (; e < n_scan && count < ContactBatch::capacity; ++e) {
        const std::size_t q = UseNear ? near_q[e] : q_begin + e;
        // (Indices widened once: 3 * i in 32-bit unsigned arithmetic would be formed, and
        // zero-extended, separately for each of the three components.)
        const std::size_t i = pi[q], j = pj[q];
        const double n0 = shift[3 * q], n1 = shift[3 * q + 1], n2 = shift[3 * q + 2];
        // r_ij = x_i - x_j + H n
        const double rx = xs[3 * i] - xs[3 * j] + (H00 * n0 + H01 * n1 + H02 * n2);
        const double ry = xs[3 * i + 1] - xs[3 * j + 1] + (H11 * n1 + H12 * n2);
        const double rz = xs[3 * i + 2] - xs[3 * j + 2] + H22 * n2;
        const double r2 = rx * rx + ry * ry + rz * rz,
                     touch = Uniform ? touch_uniform : Rs[i] + Rs[j], touch2 = touch * touch;
        // Touching: r^2 < (R_i + R_j)^2 (no sqrt), except in the narrow band |r^2 - (R_i + R_j)^2| <=
        // 8 eps (R_i + R_j)^2, where rounding could decide otherwise than the reference's exact test
        // r < R_i + R_j: there that test, so that both kernels find the same contacts. Each test is
        // one compare and one rarely taken branch: about half the entries touch, and a branch on
        // touching (GCC made one of `a & !b`) is mispredicted that often (~15% of the step).
        bool touching = r2 < touch2;
        if (std::abs(r2 - touch2) <= eps8 * touch2) [[unlikely]]
          touching = std::sqrt(r2) < touch;
        if (was_touching[q] > touching) [[unlikely]] {  // the contact opened: springs to zero
          if constexpr (T == Tangential::linear_history) xi[3 * q] = xi[3 * q + 1] = xi[3 * q + 2] = 0;
          if constexpr (Rolling) xi_roll[3 * q] = xi_roll[3 * q + 1] = xi_roll[3 * q + 2] = 0;
          if constexpr (Tw != Twisting::none) xi_twist[q] = 0;
        }
        was_touching[q] = touching;
        b.q[count] = static_cast<std::uint32_t>(q);
        b.i[count] = static_cast<std::uint32_t>(i);
        b.j[count] = static_cast<std::uint32_t>(j);
        b.rx[count] = rx;
        b.ry[count] = ry;
        b.rz[count] = rz;
        b.r2[count] = r2;
        if constexpr (Sheared) {
          b.dvx[count] = D00 * n0 + D01 * n1 + D02 * n2;
          b.dvy[count] = D11 * n1 + D12 * n2;
          b.dvz[count] = D22 * n2;
        }
        count += touching;
        if constexpr (MakeNear) {
          const double reach = touch + near_skin;
          near_q[n_near] = static_cast<std::uint32_t>(q);
          n_near += r2 < reach * reach;
        }
      }
      b.n = count;
      return e;
    };
    // Sums in list order across the chunks. W_ab = sum r_a F_b, as nine locals (an Eigen matrix
    // here lived on the stack, a store and reload per contact).
    double w00 = 0, w01 = 0, w02 = 0, w10 = 0, w11 = 0, w12 = 0, w20 = 0, w21 = 0, w22 = 0;
    double overlap = 0;
    std::size_t slab_contacts = 0;
    std::size_t e = 0;
    do {
      if (use_near) e = scan.template operator()<true, false>(e);
      else if (make_near) e = scan.template operator()<false, true>(e);
      else e = scan.template operator()<false, false>(e);
      const std::size_t count = b.n;
      overlap = std::max(overlap, contact_law_batch<T, Rolling, Tw, Uniform, Sheared>(law_, inputs, dt, update_history, b));
      const double *const fx = b.fx, *const fy = b.fy, *const fz = b.fz;
      const double *const tix = b.ti_x, *const tiy = b.ti_y, *const tiz = b.ti_z;
      const double *const tjx = b.tj_x, *const tjy = b.tj_y, *const tjz = b.tj_z;
      const std::uint32_t *const bi = b.i, *const bj = b.j;
      const double *const brx = b.rx, *const bry = b.ry, *const brz = b.rz;
      for (std::size_t t = 0; t < count; ++t) {
        const std::size_t i = bi[t], j = bj[t];  // (widened: see pass A)
        const double Fx = fx[t], Fy = fy[t], Fz = fz[t], rx = brx[t], ry = bry[t], rz = brz[t];
        F_out[3 * i] += Fx;
        F_out[3 * i + 1] += Fy;
        F_out[3 * i + 2] += Fz;
        F_out[3 * j] -= Fx;
        F_out[3 * j + 1] -= Fy;
        F_out[3 * j + 2] -= Fz;
        if constexpr (has_torque) {
          T_out[3 * i] += tix[t];
          T_out[3 * i + 1] += tiy[t];
          T_out[3 * i + 2] += tiz[t];
          T_out[3 * j] += tjx[t];
          T_out[3 * j + 1] += tjy[t];
          T_out[3 * j + 2] += tjz[t];
        }
        w00 += rx * Fx, w01 += rx * Fy, w02 += rx * Fz;
        w10 += ry * Fx, w11 += ry * Fy, w12 += ry * Fz;
        w20 += rz * Fx, w21 += rz * Fy, w22 += rz * Fz;
        if (PV) {
          const double half[9] = {0.5 * rx * Fx, 0.5 * rx * Fy, 0.5 * rx * Fz,
                                  0.5 * ry * Fx, 0.5 * ry * Fy, 0.5 * ry * Fz,
                                  0.5 * rz * Fx, 0.5 * rz * Fy, 0.5 * rz * Fz};
          for (int a = 0; a < 9; ++a) {
            PV[9 * i + a] += half[a];
            PV[9 * j + a] += half[a];
          }
        }
        ++Z_out[i];
        ++Z_out[j];
      }
      if (update_history) {  // the advanced springs back to their list entries
        for (std::size_t t = 0; t < count; ++t) {
          const std::size_t q = b.q[t];
          if constexpr (T == Tangential::linear_history) {
            xi[3 * q] = b.xi_x[t];
            xi[3 * q + 1] = b.xi_y[t];
            xi[3 * q + 2] = b.xi_z[t];
          }
          if constexpr (Rolling) {
            xi_roll[3 * q] = b.roll_x[t];
            xi_roll[3 * q + 1] = b.roll_y[t];
            xi_roll[3 * q + 2] = b.roll_z[t];
          }
          if constexpr (Tw != Twisting::none) xi_twist[q] = b.twist[t];
        }
      }
      slab_contacts += count;
    } while (e < n_scan);
    if (make_near) near.resize(n_near);
    Eigen::Matrix3d virial;
    virial << w00, w01, w02, w10, w11, w12, w20, w21, w22;
    sums.virial[k] = virial;
    sums.contacts[k] = slab_contacts;
    sums.overlap[k] = overlap;
  };
  run_parity_phases(K, team, slab);
  if (make_near) {
    near_valid_ = true;
    near_position_ = p.position;
    near_H_ = box.matrix();
    near_origin_ = box.origin();
  }
  sums.add_to(out);
}


void ContactKernel::compute(const Box& box, const Particles& p, const std::vector<double>& mass,
                            double dt, bool update_history, ContactForces& out) {
  const std::size_t n = p.size();
  if (p.radius.size() != n || p.velocity.size() != 3 * n || p.omega.size() != 3 * n ||
      mass.size() != n)
    throw InputError("the fast contact kernel needs radius, velocity, omega and mass for every particle");
  moved_since_near_ = INFINITY;
  const BuildDecision& d = decision_;
  const bool decided = d.valid && d.n == n && d.H == box.matrix() && d.origin == box.origin();
  if (decided) moved_since_near_ = d.moved_since_near;
  const bool build_now = decided ? d.build : needs_build(box, p, &moved_since_near_);
  decision_.valid = false;
  if (build_now) {
    const bool from_reference = !reference_positions_.empty();
    build(box, p);
    // A list rebuilt from a checkpoint's reference positions: if the uninterrupted run would
    // have rebuilt from the current positions at this very call, do so too.
    if (from_reference && needs_build(box, p)) build(box, p);
    moved_since_near_ = INFINITY;  // build() dropped the near list
  }
  out.force.resize(3 * n);
  out.torque.resize(3 * n);
  out.contacts.resize(n);
  parallel_for(static_cast<long>(n), pass_team(static_cast<long>(n), kernel_pass_min_particles, threads_), [&](long i) {
    for (int c = 0; c < 3; ++c) out.force[3 * i + c] = out.torque[3 * i + c] = 0.0;
    out.contacts[i] = 0;
  });
  if (per_particle_virial_)
    out.particle_virial.assign(9 * n, 0.0);
  else
    out.particle_virial.clear();
  out.virial.setZero();
  out.n_contacts = 0;
  out.max_overlap_ratio = 0;
  // The runtime -> compile-time dispatch on the feature set (dispatch_features, shared with the
  // walls) and on uniform radii and masses.
  const bool uniform = uniform_radius_ && n > 0 &&
                       std::all_of(mass.begin(), mass.end(), [m0 = mass[0]](double m) { return m == m0; });
  // A moving box (Lees-Edwards) runs the instances with the image velocities.
  auto with_uniform = [&]<Tangential T, bool Rl, Twisting Tw>() {
    if (sheared_) {
      if (uniform) pair_forces<T, Rl, Tw, true, true>(box, p, mass, dt, update_history, out);
      else pair_forces<T, Rl, Tw, false, true>(box, p, mass, dt, update_history, out);
    } else if (uniform) {
      pair_forces<T, Rl, Tw, true, false>(box, p, mass, dt, update_history, out);
    } else {
      pair_forces<T, Rl, Tw, false, false>(box, p, mass, dt, update_history, out);
    }
  };
  dispatch_features(law_, with_uniform);
}

}  // namespace jampack::fast
