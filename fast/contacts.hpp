// Fast granular contact forces: cell list + Verlet list with a skin, OpenMP, deterministic.
// The same law as reference/contacts.hpp (LAMMPS `pair_style granular`, dem-model.md §1), the
// same conventions (pair (i, j) with i the smaller id, r_ij = x_i - x_j, forces on i, history
// stored from i's side), a different algorithm:
//
// Neighbour list. Fractional coordinates s = H^-1 (x - origin), wrapped into [0,1)^3, are binned
// into n_a = floor(w_a / r_list) cells per axis (w_a the perpendicular width, r_list =
// 2 R_max + skin). A pair closer than r_list differs by |ds_a| <= |r| / w_a < 1/n_a, so it lies in
// adjacent cells, and (since w_a >= 2 r_list is required) its minimum image is the rounded
// fractional difference: no 27-image search. Each pair stores the integer image shift n with
// r_ij = x_i - x_j + H n, valid until the next build whatever the integrator does to the
// positions between builds. The list is rebuilt when a particle has moved more than skin/2 since
// the last build (then no pair can have come closer than R_i + R_j unnoticed), when the box or the
// particle count changes, or on request.
//
// History. Springs live beside their list entry (arrays allocated only for the enabled slots:
// a frictionless scene has none). At a rebuild they are carried over by particle id, so they
// survive list rebuilds and any re-ordering of the particle arrays (spatial sorting) between
// calls; a pair that is in the list but not touching has zero springs, as in the reference.
//
// Not periodic in z: s_z is not wrapped, the z layers cover [min s_z, max s_z] of the particles,
// neighbour layers do not wrap, image shifts have n_z = 0, and a pair of slabs is owned by the
// lower one (no wrap, so any number of slabs alternates safely).
//
// Threads without races, and bitwise reproducible for any thread count: the cell layers along
// the third lattice direction are grouped into K slabs (K even, each >= one cell, i.e. >= r_list
// thick), and every pair is owned by the slab of one of its particles such that its two
// particles lie in the owner slab or the next one. Slabs of one parity are then disjoint in
// what they write; they run in parallel, the two parities one after the other, and each slab's
// pairs are summed in a fixed order. Virial and contact counts are summed per slab, then over
// slabs in order.
//
// Twin: reference/contacts.hpp. Gate: compare/contacts_compare.hpp.
#pragma once
#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/box.hpp"
#include "core/contact_forces.hpp"
#include "core/contact_history.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"
#include "fast/contact_law.hpp"

namespace jampack::fast {

using HistoryRecord = ContactHistoryRecord;

class ContactKernel {
 public:
  // skin: neighbour-list skin in length units (> 0); threads: 0 = OpenMP's default (up to
  // kernel_pass_min_particles particles every pass runs on the calling thread: core/parallel_for.hpp).
  // Without periodic_z (a bed between z walls) pairs join through in-plane images only, and the
  // cell layers along z span the particles' current z range (so a bed open at the top, whose
  // particles leave the box's z extent, is still binned correctly).
  ContactKernel(const InteractionParams& law, double skin, int threads = 0, bool periodic_z = true);

  // Forces, torques, contact numbers and pair virial of every contact, into `out` (resized).
  // Needs radius, velocity, omega and one mass per particle. With update_history the springs
  // advance by dt (every LAMMPS force call but the first of a run); without, they are read only.
  // Throws InputError if the box is too small for the list cutoff.
  void compute(const Box& box, const Particles& particles, const std::vector<double>& mass,
               double dt, bool update_history, ContactForces& out);

  // Springs of the pairs that were touching at the last compute, sorted by (id_i, id_j).
  std::vector<HistoryRecord> history() const;
  // Replaces the history (e.g. from a checkpoint); taken over at the next compute, which rebuilds.
  void set_history(std::vector<HistoryRecord> records);
  // The box velocity H_dot the images move with (Lees-Edwards, sim/shear.hpp): for
  // r_ij = x_i - x_j + H n the relative velocity becomes v_i - v_j + H_dot n. Zero: none.
  void set_box_rate(const Eigen::Matrix3d& rate) {
    box_rate_ = rate;
    sheared_ = (rate.array() != 0.0).any();
  }
  // Also compute ContactForces::particle_virial (off by default: the dynamics do not need it).
  void set_per_particle_virial(bool on) { per_particle_virial_ = on; }
  // Whether the next compute on this state rebuilds the list (the moment to re-sort particles).
  // The decision (and the displacement test behind it) is kept for that compute, which must come
  // next, on this box and these positions (re-ordered by the caller only if this returned true);
  // a compute on another box or particle count decides afresh.
  bool will_rebuild(const Box& box, const Particles& p) const;
  // Positions at the last list build, and the skin: with the springs, what a checkpoint needs so
  // that a restarted run rebuilds the identical list (same cells, slabs and pair order) and
  // continues bit for bit. set_list_reference makes the next build use these positions.
  const std::vector<double>& list_reference_positions() const { return built_position_; }
  double skin() const { return skin_; }
  // `box`: the box of that build, when it differs from the one the next compute gets (a barostat).
  void set_list_reference(std::vector<double> positions, std::optional<Box> box = std::nullopt) {
    reference_positions_ = std::move(positions);
    reference_box_ = std::move(box);
    rebuild_requested_ = true;
  }
  // The box of the last build (origin, cell matrix).
  Box list_box() const { return Box::from_matrix(built_origin_, built_H_, "the list's box"); }

  // Near-list skin (default skin / 4; 0 scans the whole list every step, for tests and audits:
  // the forces are bitwise the same either way). near_steps: computes served by the near list.
  void set_near_skin(double near_skin) {
    near_skin_ = near_skin;
    near_valid_ = false;
  }
  std::size_t near_steps() const { return near_steps_; }

  std::size_t builds() const { return builds_; }
  std::size_t list_pairs() const { return pair_i_.size(); }

 private:
  void build(const Box& box, const Particles& p);
  // list_stale, or a displacement beyond skin/2; with moved_since_near as max_displacement's
  // (left untouched when the list is stale: max_displacement is then not evaluated).
  bool needs_build(const Box& box, const Particles& p, double* moved_since_near = nullptr) const;
  bool list_stale(const Box& box, const Particles& p) const;  // box, count, order or request
  // max |x - x_build|; with moved_since_near also max |x - x_near| (INFINITY without a near list).
  // When the box has changed since (a barostat), x_build is first carried affinely into the
  // current box, x_build -> o + H H_build^-1 (x_build - o_build): what moves a particle with the
  // box is not a displacement.
  double max_displacement(const Box& box, const Particles& p, double* moved_since_near = nullptr) const;
  // The skin a list made with `skin` in the box (H_then) still guarantees in `box`: a pair left
  // out had |r| >= 2 R_max + skin then, so |M r| >= s_min(M) (2 R_max + skin) now, with
  // M = H H_then^-1 and s_min its smallest singular value; the list stays complete while twice the
  // largest (mapped) displacement is below s_min(M) (2 R_max + skin) - 2 R_max. Equal boxes: skin.
  double effective_skin(const Box& box, const Eigen::Matrix3d& H_then, double skin) const;
  std::vector<HistoryRecord> touching_records() const;  // unsorted, list order
  template <Tangential T, bool Rolling, Twisting Tw, bool Uniform, bool Sheared>
  void pair_forces(const Box& box, const Particles& p, const std::vector<double>& mass, double dt,
                   bool update_history, ContactForces& out);

  InteractionParams law_;
  Features features_;
  double skin_;
  int threads_;
  bool periodic_z_;
  bool rebuild_requested_ = true;
  bool per_particle_virial_ = false;
  bool sheared_ = false;
  Eigen::Matrix3d box_rate_ = Eigen::Matrix3d::Zero();
  std::size_t builds_ = 0;

  // State at the last build (box, positions, largest radius) and at the last near-list build.
  Eigen::Matrix3d built_H_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d built_origin_ = Eigen::Vector3d::Zero();
  double built_r_max_ = 0;
  Eigen::Matrix3d near_H_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d near_origin_ = Eigen::Vector3d::Zero();
  std::vector<double> built_position_;
  std::vector<std::int64_t> built_id_;

  // The list: pair p joins particle indices pair_i_[p] (smaller id) and pair_j_[p], image shift
  // n = pair_shift_[3p..3p+2] (r_ij = x_i - x_j + H n; 6 bytes where H n would take 24); pairs of
  // slab k are
  // [slab_begin_[k], slab_begin_[k+1]).
  std::vector<std::uint32_t> pair_i_, pair_j_;
  std::vector<std::int16_t> pair_shift_;
  std::vector<std::size_t> slab_begin_;
  std::vector<std::uint8_t> touching_;
  // Every radius equal at the last build (the list's cut-off R_i + R_j + skin already takes the
  // radii as fixed between builds); with every mass equal at the current compute, the law runs
  // its Uniform instance.
  bool uniform_radius_ = false;
  // History per pair, only for the enabled slots.
  std::vector<double> xi_, xi_roll_, xi_twist_;
  // History waiting to be attached at the next build (from set_history or the previous list).
  std::vector<HistoryRecord> pending_;
  bool pending_set_ = false;
  std::vector<double> reference_positions_;  // for the next build, if set (restart)
  std::optional<Box> reference_box_;         // the box of that build, if it was another
  std::vector<ContactBatch> batches_;          // scratch of pair_forces, one per thread

  // Near list, a second Verlet level inside the first: per slab, the list entries q with
  // r < R_i + R_j + near_skin at the step it was made (in list order), and the positions then.
  // While no particle has moved more than near_skin / 2 since, an entry left out cannot touch, so
  // the step scans only the near entries and finds exactly the contacts (in the same order) that
  // a full scan finds: results are bitwise those of a full scan. In a packing at rest the near
  // list holds ~1.5 entries per contact against ~3 for the full list.
  double near_skin_ = 0;          // skin / 4 (set in the constructor)
  double moved_since_near_ = 0;   // of the current compute
  // will_rebuild's decision for the next compute (one displacement test per step, not two).
  struct BuildDecision {
    bool valid = false, build = false;
    double moved_since_near = 0;
    std::size_t n = 0;
    Eigen::Matrix3d H;
    Eigen::Vector3d origin;
  };
  mutable BuildDecision decision_;
  bool near_valid_ = false;
  std::size_t near_steps_ = 0;
  std::vector<double> near_position_;
  std::vector<std::vector<std::uint32_t>> near_;  // per slab
};

}  // namespace jampack::fast
