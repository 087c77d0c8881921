// All the forces of a DEM scene on its particles, by one kernel family: pair contacts, flat
// walls, gravity. The one interface over the reference twins (reference/contacts, reference/walls:
// all pairs, history maps) and the fast ones (fast/contacts, fast/walls: cell + Verlet list,
// OpenMP), used by `jampack forces`, `jampack nve` and the gate (compare/contacts_compare).
//
// Order of the terms, as LAMMPS applies them (pair, then fix wall/gran, then fix gravity):
//   F_i = sum_j F_ij + F_wall,i + m_i g,   tau_i = sum_j tau_ij + tau_wall,i.
// The pair virial holds the pair forces only (walls and gravity are external forces); the wall
// contacts are counted and summed apart (ContactForces::n_wall_contacts, wall_force).
// What the scene does not use costs nothing: no wall kernel without walls, no gravity loop
// without gravity, and the pair and wall kernels are instantiated for their feature sets.
#pragma once
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "core/contact_forces.hpp"
#include "core/contact_history.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"

namespace jampack::sim {

// The neighbour-list skin a run uses: `requested` if > 0, else 0.1 of the scene's diameter.
inline double list_skin(double requested, const ParticleParams& particles) {
  return requested > 0 ? requested : 0.1 * particles.diameter;
}

struct SceneLaw {
  InteractionParams pair;
  WallParams walls;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // acceleration, length/time^2
  SceneLaw() = default;
  SceneLaw(const InteractionParams& p) : pair(p) {}  // NOLINT: a pair law alone is a scene
  explicit SceneLaw(const Scene& s);
  // A bed between z walls is periodic in x and y only.
  bool periodic_z() const { return !walls.any(); }
  bool has_gravity() const { return gravity != Eigen::Vector3d::Zero(); }
  // Whether any term can exert a torque: tangential, rolling or twisting in the pair law, or in
  // the walls' law when there are walls. Without, the integrator may leave the spins alone.
  bool has_torque() const;
  // Whether any term keeps springs between steps (Features::springs), in the pair law or, with
  // walls, in the walls' law: then only H5MD keeps a complete state.
  bool has_springs() const;
};

class SceneForces {
 public:
  virtual ~SceneForces() = default;
  // Forces, torques, contact numbers, virial and wall sums of the current state into `out`;
  // springs advance by dt if update (every LAMMPS force call but a run's first).
  virtual void compute(const Box& box, const Particles& p, const std::vector<double>& mass,
                       double dt, bool update, ContactForces& out) = 0;
  // Pair springs of the touching pairs, sorted by (id_i, id_j); wall springs sorted by id.
  virtual std::vector<ContactHistoryRecord> history() const = 0;
  virtual void set_history(const std::vector<ContactHistoryRecord>& h) = 0;
  virtual std::vector<ContactHistoryRecord> wall_history() const = 0;
  virtual void set_wall_history(const std::vector<ContactHistoryRecord>& h) = 0;
  virtual std::string description() const = 0;
  virtual void set_per_particle_virial(bool on) = 0;
  // The box velocity H_dot the pair images move with (Lees-Edwards; RunState::box_rate), taken by
  // every compute after it; zero (the default): none.
  virtual void set_box_rate(const Eigen::Matrix3d& rate) = 0;
  // Fast kernel only (the reference keeps no list): whether the next compute rebuilds the list
  // from the current positions (the moment to re-sort particles), the list reference positions a
  // checkpoint records, and the number of list builds.
  virtual bool will_rebuild_from_current(const Box&, const Particles&) const { return false; }
  virtual std::vector<double> list_reference() const { return {}; }
  // The box of the last list build as origin (3) and cell matrix (9, row-major); empty if none.
  virtual std::vector<double> list_reference_box() const { return {}; }
  // `box`: as list_reference_box() gave it (empty: the box of the next compute).
  virtual void set_list_reference(std::vector<double>, const std::vector<double>& box = {}) { (void)box; }
  virtual std::size_t list_builds() const { return 0; }
  // Whether the run keeps the particles in cell order (a kernel with a cell list) or in id order.
  virtual bool orders_by_cell() const { return false; }
};

// The box of a list_reference_box() record (origin 3, row-major cell matrix 9).
Box list_box_from_record(const std::vector<double>& record);

// kernel: "reference" or "fast" (InputError otherwise); skin in length units (fast only);
// threads 0 = OpenMP's default.
std::unique_ptr<SceneForces> make_scene_forces(const std::string& kernel, const SceneLaw& law,
                                               double skin, int threads = 0);

}  // namespace jampack::sim
