#include "app/dem_state.hpp"

#include <algorithm>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/snapshot_io.hpp"
#include "fast/contacts.hpp"
#include "reference/contacts.hpp"

namespace jampack::app {

DemState load_dem_state(const std::string& input, long frame, const std::string& case_file) {
  DemState d;
  d.scene = read_scene(case_file);
  io::ReadOptions ro;
  ro.frame = frame;
  d.snapshot = io::read_snapshot(input, ro);
  Particles& p = d.snapshot.particles;
  const std::size_t n = p.size();
  if (!p.has_radius()) p.radius.assign(n, 0.5 * d.scene.particles.diameter);
  if (!p.has_velocity()) p.velocity.assign(3 * n, 0.0);
  if (!p.has_omega()) p.omega.assign(3 * n, 0.0);
  if (p.force.size() != 3 * n) p.force.assign(3 * n, 0.0);
  if (p.torque.size() != 3 * n) p.torque.assign(3 * n, 0.0);
  d.mass = sphere_masses(p, d.scene.particles.density);
  // The fastest mode belongs to the lightest sphere (rates ~ k/m; twisting ~ k/(m R^2)).
  if (n > 0) {
    const std::size_t light = static_cast<std::size_t>(
        std::min_element(d.mass.begin(), d.mass.end()) - d.mass.begin());
    const StabilityLimit lim = stability_limit(d.scene.interaction, d.mass[light], p.radius[light]);
    if (d.scene.dt > lim.dt_max)
      throw InputError(fmt::format(
          "{}: [run] dt = {} exceeds the velocity-Verlet stability limit {:.6g} of the {} mode "
          "for the lightest sphere of {} (id {}, mass {:.6g}, radius {:.6g}); expected dt well "
          "below it",
          case_file, d.scene.dt, lim.dt_max, lim.mode, input, p.id[light], d.mass[light],
          p.radius[light]));
  }
  return d;
}

namespace {

class ReferenceEngine : public ContactEngine {
 public:
  explicit ReferenceEngine(const InteractionParams& law) : law_(law) {}
  void compute(const Snapshot& s, const std::vector<double>& mass, double dt, bool update,
               ContactForces& out) override {
    out = reference::contact_forces(s.box, s.particles, mass, law_, history_, dt, update,
                                    per_particle_virial_);
  }
  void set_per_particle_virial(bool on) override { per_particle_virial_ = on; }
  std::vector<ContactHistoryRecord> history() const override {
    std::vector<ContactHistoryRecord> out;
    for (const auto& [key, h] : history_) {
      ContactHistoryRecord r;
      r.id_i = key.first;
      r.id_j = key.second;
      for (int c = 0; c < 3; ++c) {
        r.xi[c] = h.xi(c);
        r.xi_roll[c] = h.xi_roll(c);
      }
      r.xi_twist = h.xi_twist;
      out.push_back(r);
    }
    return out;
  }
  void set_history(const std::vector<ContactHistoryRecord>& h) override {
    history_.clear();
    for (const auto& r : h) {
      reference::PairHistory ph;
      ph.xi = Eigen::Vector3d(r.xi[0], r.xi[1], r.xi[2]);
      ph.xi_roll = Eigen::Vector3d(r.xi_roll[0], r.xi_roll[1], r.xi_roll[2]);
      ph.xi_twist = r.xi_twist;
      history_[{r.id_i, r.id_j}] = ph;
    }
  }
  std::string description() const override { return "reference (all pairs, O(N^2))"; }

 private:
  InteractionParams law_;
  reference::HistoryMap history_;
  bool per_particle_virial_ = false;
};

class FastEngine : public ContactEngine {
 public:
  FastEngine(const InteractionParams& law, double skin, int threads)
      : kernel_(law, skin, threads), skin_(skin) {}
  void compute(const Snapshot& s, const std::vector<double>& mass, double dt, bool update,
               ContactForces& out) override {
    kernel_.compute(s.box, s.particles, mass, dt, update, out);
    reference_pending_ = false;
  }
  bool will_rebuild_from_current(const Snapshot& s) const override {
    return !reference_pending_ && kernel_.will_rebuild(s.box, s.particles);
  }
  std::vector<double> list_reference() const override { return kernel_.list_reference_positions(); }
  void set_per_particle_virial(bool on) override { kernel_.set_per_particle_virial(on); }
  void set_list_reference(std::vector<double> x) override {
    kernel_.set_list_reference(std::move(x));
    reference_pending_ = true;
  }
  std::vector<ContactHistoryRecord> history() const override { return kernel_.history(); }
  void set_history(const std::vector<ContactHistoryRecord>& h) override { kernel_.set_history(h); }
  std::string description() const override {
    return fmt::format("fast (cell + Verlet list, skin {}, {} list builds)", skin_, kernel_.builds());
  }

 private:
  fast::ContactKernel kernel_;
  double skin_;
  bool reference_pending_ = false;
};

}  // namespace

std::unique_ptr<ContactEngine> make_contact_engine(const std::string& kernel,
                                                   const InteractionParams& law, double skin,
                                                   int threads) {
  if (kernel == "reference") return std::make_unique<ReferenceEngine>(law);
  if (kernel == "fast") return std::make_unique<FastEngine>(law, skin, threads);
  throw InputError(fmt::format("--kernel '{}': expected 'reference' or 'fast'", kernel));
}

Eigen::Matrix3d pressure_tensor(const Snapshot& s, const std::vector<double>& mass,
                                const Eigen::Matrix3d& virial) {
  const Particles& p = s.particles;
  Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d v(p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
    const Eigen::Vector3d w(p.omega[3 * i], p.omega[3 * i + 1], p.omega[3 * i + 2]);
    K += mass[i] * v * v.transpose() + 0.4 * mass[i] * p.radius[i] * p.radius[i] * w * w.transpose();
  }
  return (K + virial) / s.box.volume();
}

}  // namespace jampack::app
