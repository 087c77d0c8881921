#include "sim/scene_forces.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "fast/contacts.hpp"
#include "fast/walls.hpp"
#include "reference/contacts.hpp"
#include "reference/walls.hpp"
#include "sim/parallel_pass.hpp"

namespace jampack::sim {

SceneLaw::SceneLaw(const Scene& s) : pair(s.interaction), walls(s.walls) {
  gravity = Eigen::Vector3d(s.gravity[0], s.gravity[1], s.gravity[2]);
}

bool SceneLaw::has_torque() const {
  return features_of(pair).torque() || (walls.any() && features_of(walls.law).torque());
}

bool SceneLaw::has_springs() const {
  return features_of(pair).springs() || (walls.any() && features_of(walls.law).springs());
}

Box list_box_from_record(const std::vector<double>& record) {
  if (record.size() != 12)
    throw InputError(fmt::format("the checkpoint's list box: {} values, expected 12 (origin, cell "
                                 "matrix)", record.size()));
  Eigen::Matrix3d H;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) H(r, c) = record[3 + 3 * r + c];
  return Box::from_matrix(Eigen::Vector3d(record[0], record[1], record[2]), H,
                          "the checkpoint's list box");
}

namespace {

// F_i += m_i g (LAMMPS fix gravity). Element-wise: the same bits for any thread count.
void add_gravity(const Eigen::Vector3d& g, const std::vector<double>& mass, ContactForces& out) {
  const long n = static_cast<long>(mass.size());
  parallel_for(n, particle_pass_team(n), [&](long i) {
    for (int c = 0; c < 3; ++c) out.force[3 * i + c] += mass[i] * g(c);
  });
}

class ReferenceForces : public SceneForces {
 public:
  explicit ReferenceForces(const SceneLaw& law) : law_(law) {}
  void compute(const Box& box, const Particles& p, const std::vector<double>& mass, double dt,
               bool update, ContactForces& out) override {
    out = reference::contact_forces(box, p, mass, law_.pair, history_, dt, update,
                                    per_particle_virial_, law_.periodic_z(), box_rate_);
    if (law_.walls.any())
      reference::add_wall_forces(law_.walls, p, mass, wall_history_, dt, update, out);
    if (law_.has_gravity()) add_gravity(law_.gravity, mass, out);
  }
  void set_per_particle_virial(bool on) override { per_particle_virial_ = on; }
  void set_box_rate(const Eigen::Matrix3d& rate) override { box_rate_ = rate; }
  std::vector<ContactHistoryRecord> history() const override {
    std::vector<ContactHistoryRecord> out;
    for (const auto& [key, h] : history_) out.push_back(record(key.first, key.second, h));
    return out;
  }
  void set_history(const std::vector<ContactHistoryRecord>& h) override {
    history_.clear();
    for (const auto& r : h) history_[{r.id_i, r.id_j}] = springs(r);
  }
  std::vector<ContactHistoryRecord> wall_history() const override {
    std::vector<ContactHistoryRecord> out;
    for (const auto& [id, h] : wall_history_) out.push_back(record(id, 0, h));
    return out;
  }
  void set_wall_history(const std::vector<ContactHistoryRecord>& h) override {
    wall_history_.clear();
    for (const auto& r : h) wall_history_[r.id_i] = springs(r);
  }
  std::string description() const override { return "reference (all pairs, O(N^2))"; }

 private:
  static ContactHistoryRecord record(std::int64_t i, std::int64_t j, const reference::PairHistory& h) {
    ContactHistoryRecord r;
    r.id_i = i;
    r.id_j = j;
    for (int c = 0; c < 3; ++c) {
      r.xi[c] = h.xi(c);
      r.xi_roll[c] = h.xi_roll(c);
    }
    r.xi_twist = h.xi_twist;
    return r;
  }
  static reference::PairHistory springs(const ContactHistoryRecord& r) {
    reference::PairHistory ph;
    ph.xi = Eigen::Vector3d(r.xi[0], r.xi[1], r.xi[2]);
    ph.xi_roll = Eigen::Vector3d(r.xi_roll[0], r.xi_roll[1], r.xi_roll[2]);
    ph.xi_twist = r.xi_twist;
    return ph;
  }
  SceneLaw law_;
  reference::HistoryMap history_;
  reference::WallHistoryMap wall_history_;
  bool per_particle_virial_ = false;
  Eigen::Matrix3d box_rate_ = Eigen::Matrix3d::Zero();
};

class FastForces : public SceneForces {
 public:
  FastForces(const SceneLaw& law, double skin, int threads)
      : law_(law), pairs_(law.pair, skin, threads, law.periodic_z()), skin_(skin) {
    if (law.walls.any()) walls_ = std::make_unique<fast::WallKernel>(law.walls, threads);
  }
  void compute(const Box& box, const Particles& p, const std::vector<double>& mass, double dt,
               bool update, ContactForces& out) override {
    pairs_.compute(box, p, mass, dt, update, out);
    out.n_wall_contacts = 0;
    out.wall_force.setZero();
    if (walls_) walls_->add(p, mass, dt, update, out);
    if (law_.has_gravity()) add_gravity(law_.gravity, mass, out);
    reference_pending_ = false;
  }
  bool will_rebuild_from_current(const Box& box, const Particles& p) const override {
    return !reference_pending_ && pairs_.will_rebuild(box, p);
  }
  std::vector<double> list_reference() const override { return pairs_.list_reference_positions(); }
  void set_per_particle_virial(bool on) override { pairs_.set_per_particle_virial(on); }
  void set_box_rate(const Eigen::Matrix3d& rate) override { pairs_.set_box_rate(rate); }
  std::vector<double> list_reference_box() const override {
    if (pairs_.list_reference_positions().empty()) return {};
    const Box b = pairs_.list_box();
    std::vector<double> v(b.origin().data(), b.origin().data() + 3);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v.push_back(b.matrix()(r, c));
    return v;
  }
  void set_list_reference(std::vector<double> x, const std::vector<double>& box) override {
    std::optional<Box> b;
    if (box.size() == 12) b = list_box_from_record(box);
    pairs_.set_list_reference(std::move(x), std::move(b));
    reference_pending_ = true;
  }
  std::size_t list_builds() const override { return pairs_.builds(); }
  bool orders_by_cell() const override { return true; }
  std::vector<ContactHistoryRecord> history() const override { return pairs_.history(); }
  void set_history(const std::vector<ContactHistoryRecord>& h) override { pairs_.set_history(h); }
  std::vector<ContactHistoryRecord> wall_history() const override {
    return walls_ ? walls_->history() : std::vector<ContactHistoryRecord>{};
  }
  void set_wall_history(const std::vector<ContactHistoryRecord>& h) override {
    if (walls_) walls_->set_history(h);
  }
  std::string description() const override {
    return fmt::format("fast (cell + Verlet list, skin {}, {} list builds)", skin_, pairs_.builds());
  }

 private:
  SceneLaw law_;
  fast::ContactKernel pairs_;
  std::unique_ptr<fast::WallKernel> walls_;
  double skin_;
  bool reference_pending_ = false;
};

}  // namespace

std::unique_ptr<SceneForces> make_scene_forces(const std::string& kernel, const SceneLaw& law,
                                               double skin, int threads) {
  if (kernel == "reference") return std::make_unique<ReferenceForces>(law);
  if (kernel == "fast") return std::make_unique<FastForces>(law, skin, threads);
  throw InputError(fmt::format("--kernel '{}': expected 'reference' or 'fast'", kernel));
}

}  // namespace jampack::sim
