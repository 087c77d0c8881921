// What `jampack forces` and `jampack nve` share: a scene applied to a configuration read from a
// file (radii, velocities, spins defaulted where the file has none; masses; the time-step limit
// for the file's smallest sphere), and the contact kernel chosen on the command line.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/contact_forces.hpp"
#include "core/contact_params.hpp"
#include "core/particles.hpp"

namespace jampack::app {

struct DemState {
  Scene scene;
  Snapshot snapshot;
  std::vector<double> mass;
};

// Reads both files; throws InputError naming the case file's [run] dt if it exceeds the stability
// limit of the smallest sphere in the configuration.
DemState load_dem_state(const std::string& input, long frame, const std::string& case_file);

// One interface over the two contact kernels (reference: all pairs; fast: cell + Verlet list).
class ContactEngine {
 public:
  virtual ~ContactEngine() = default;
  // Forces, torques etc. of the current state into out; springs advance by dt if update.
  virtual void compute(const Snapshot& s, const std::vector<double>& mass, double dt, bool update,
                       ContactForces& out) = 0;
  virtual std::vector<ContactHistoryRecord> history() const = 0;
  virtual void set_history(const std::vector<ContactHistoryRecord>& h) = 0;
  virtual std::string description() const = 0;
  // Also fill ContactForces::particle_virial.
  virtual void set_per_particle_virial(bool on) = 0;
  // Fast kernel only (the reference keeps no list): whether the next compute rebuilds the list
  // from the current positions (then the caller may re-sort the particles first), and the list
  // reference positions a checkpoint records.
  virtual bool will_rebuild_from_current(const Snapshot&) const { return false; }
  virtual std::vector<double> list_reference() const { return {}; }
  virtual void set_list_reference(std::vector<double>) {}
};
// kernel: "reference" or "fast" (InputError otherwise); skin in length units (fast only).
std::unique_ptr<ContactEngine> make_contact_engine(const std::string& kernel,
                                                   const InteractionParams& law, double skin,
                                                   int threads);

// Stress of a DEM state as LAMMPS `compute pressure` with `temp/sphere`: (K + W) / V with
// K_ab = sum m v_a v_b + I w_a w_b (I = 2/5 m R^2) and W the pair virial.
Eigen::Matrix3d pressure_tensor(const Snapshot& s, const std::vector<double>& mass,
                                const Eigen::Matrix3d& virial);

}  // namespace jampack::app
