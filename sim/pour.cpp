#include "sim/pour.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <random>
#include <unordered_map>

#include "core/errors.hpp"

namespace jampack::sim {

namespace {

double top_of_spheres(const Particles& p, double floor_z) {
  double top = floor_z;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.position[3 * i + 2] + p.radius[i]);
  return top;
}

// Random sequential addition of `m` spheres into [0, Lx) x [0, Ly) x [bottom, top] (x, y periodic),
// appended to `p` and `mass` at rest. Returns "" or, if a sphere finds no free place in 1000 tries,
// the reason, the state untouched.
std::string place_batch(const StageSpec& stage, const Scene& scene, std::uint64_t seed, std::int64_t batch_index,
                 std::int64_t m, double bottom, double top, const Box& box, Particles& p, std::vector<double>& mass) {
  // (seed_seq takes 32-bit words: the seed's two halves, the batch index's, and a tag)
  const auto u = static_cast<std::uint64_t>(seed), b = static_cast<std::uint64_t>(batch_index);
  std::seed_seq seq{static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(u >> 32), static_cast<std::uint32_t>(b),
                    static_cast<std::uint32_t>(b >> 32), 0x706f7572u};
  std::mt19937_64 engine(seq);
  const auto uniform = [&engine] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
  const ParticleParams& pp = scene.particles;
  const double d_max = pp.diameter * (1 + pp.polydispersity);
  const double Lx = box.lx(), Ly = box.ly(), x0 = box.xlo(), y0 = box.ylo();
  // Cells of at least the largest diameter: a sphere can only overlap one in its 27 neighbours.
  const int nx = std::max(1, static_cast<int>(Lx / d_max)), ny = std::max(1, static_cast<int>(Ly / d_max));
  const int nz = std::max(1, static_cast<int>((top - bottom) / d_max));
  const double cx = Lx / nx, cy = Ly / ny, cz = (top - bottom) / nz;
  std::unordered_map<long, std::vector<std::size_t>> cells;  // cell -> indices into p (this batch)
  const auto cell_of = [&](double x, double y, double z, int& i, int& j, int& k) {
    i = std::min(nx - 1, static_cast<int>((x - x0) / cx));
    j = std::min(ny - 1, static_cast<int>((y - y0) / cy));
    k = std::clamp(static_cast<int>((z - bottom) / cz), 0, nz - 1);
  };
  const auto key = [&](int i, int j, int k) { return (static_cast<long>(k) * ny + j) * nx + i; };
  // The batch is built apart and appended whole: a batch that finds no place leaves the state as it was.
  Particles batch;
  const std::size_t first = p.size();
  const auto x_of = [&](std::size_t q) -> const double* {
    return q < first ? &p.position[3 * q] : &batch.position[3 * (q - first)];
  };
  const auto r_of = [&](std::size_t q) { return q < first ? p.radius[q] : batch.radius[q - first]; };
  for (std::int64_t s = 0; s < m; ++s) {
    double d = pp.diameter;
    if (pp.polydispersity > 0) d *= 1 + pp.polydispersity * (2 * uniform() - 1);
    const double R = 0.5 * d;
    bool placed = false;
    for (int attempt = 0; attempt < 1000 && !placed; ++attempt) {
      const double x = x0 + Lx * uniform(), y = y0 + Ly * uniform();
      const double z = bottom + R + (top - bottom - 2 * R) * uniform();
      int ci, cj, ck;
      cell_of(x, y, z, ci, cj, ck);
      bool free = true;
      for (int dk = -1; dk <= 1 && free; ++dk) {
        const int k = ck + dk;
        if (k < 0 || k >= nz) continue;
        for (int dj = -1; dj <= 1 && free; ++dj)
          for (int di = -1; di <= 1 && free; ++di) {
            const auto it = cells.find(key((ci + di + nx) % nx, (cj + dj + ny) % ny, k));
            if (it == cells.end()) continue;
            for (std::size_t q : it->second) {
              const double* xq = x_of(q);
              double dx = x - xq[0], dy = y - xq[1];
              const double dz = z - xq[2];
              dx -= Lx * std::nearbyint(dx / Lx);
              dy -= Ly * std::nearbyint(dy / Ly);
              const double reach = R + r_of(q);
              if (dx * dx + dy * dy + dz * dz < reach * reach) {
                free = false;
                break;
              }
            }
          }
      }
      if (!free) continue;
      const std::size_t q = first + batch.radius.size();
      for (double c : {x, y, z}) batch.position.push_back(c);
      batch.radius.push_back(R);
      cells[key(ci, cj, ck)].push_back(q);
      placed = true;
    }
    if (!placed)
      return fmt::format(
          "[{}] batch {}: sphere {} of {} found no place without overlap in its insertion layer ({} x {} x {:.6g}) "
          "after 1000 tries; expected a smaller batch or a thicker layer",
          stage.label, batch_index + 1, s + 1, m, Lx, Ly, top - bottom);
  }
  for (std::size_t k = 0; k < batch.radius.size(); ++k) {
    const std::size_t q = p.size();
    const double R = batch.radius[k];
    p.id.push_back(static_cast<std::int64_t>(q) + 1);
    p.type.push_back(1);
    for (int c = 0; c < 3; ++c) p.position.push_back(batch.position[3 * k + c]);
    p.radius.push_back(R);
    if (p.has_density() || q == 0) p.density.push_back(pp.density);
    if (p.has_image() || q == 0) p.image.insert(p.image.end(), {0, 0, 0});
    p.velocity.insert(p.velocity.end(), {0.0, 0.0, 0.0});
    p.omega.insert(p.omega.end(), {0.0, 0.0, 0.0});
    p.force.insert(p.force.end(), {0.0, 0.0, 0.0});
    p.torque.insert(p.torque.end(), {0.0, 0.0, 0.0});
    // (the arithmetic of sphere_masses, which a continued run recomputes the masses with)
    mass.push_back(4.0 / 3.0 * 3.14159265358979323846 * R * R * R * pp.density);
  }
  return {};
}

class PourHooks : public StepHooks {
 public:
  PourHooks(const StageSpec& stage, const Scene& scene, std::uint64_t seed, PourState& pour,
            const std::int64_t& done)
      : stage_(stage), scene_(scene), seed_(seed), pour_(pour), done_(done) {}

  void setup(RunState& s) {
    if (pour_.started) return;  // (a continued stage)
    pour_ = PourState{};
    pour_.started = true;
    insert(s, 0);
    if (!blocked_.empty()) throw NumericalError(blocked_);  // (the first batch: nothing to keep)
  }

  std::string blocked() const override { return blocked_; }

  void end_of_step(RunState& s) override {
    if (pour_.inserted >= stage_.pour_n) return;
    const std::int64_t n = done_ + 1;
    if (stage_.insert_every > 0) {
      if (n - pour_.last_insert_step >= stage_.insert_every) insert(s, n);
      return;
    }
    // Every sphere of the last batch clear of its layer (ids inserted - size + 1 .. inserted).
    const Particles& p = s.snapshot.particles;
    const std::int64_t first_id = pour_.inserted - pour_.last_batch_size + 1;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.id[i] >= first_id && p.position[3 * i + 2] + p.radius[i] >= pour_.layer_bottom) return;
    insert(s, n);
  }

 private:
  void insert(RunState& s, std::int64_t step) {
    Snapshot& snap = s.snapshot;
    const double floor_z = scene_.walls.z_lower;
    const double bottom = top_of_spheres(snap.particles, floor_z) + stage_.drop_height;
    const double top = bottom + stage_.layer;
    const std::int64_t m = std::min(stage_.batch, stage_.pour_n - pour_.inserted);
    blocked_ = place_batch(stage_, scene_, seed_, pour_.batches, m, bottom, top, snap.box, snap.particles, s.mass);
    if (!blocked_.empty()) return;
    if (top > snap.box.zhi())
      snap.box = Box::from_lammps(snap.box.xlo(), snap.box.xhi(), snap.box.ylo(), snap.box.yhi(), snap.box.zlo(),
                                  top, 0, 0, 0, "the pour's box");
    pour_.inserted += m;
    pour_.batches += 1;
    pour_.last_batch_size = m;
    pour_.last_insert_step = step;
    pour_.layer_bottom = bottom;
  }

  StageSpec stage_;
  Scene scene_;
  std::uint64_t seed_;
  PourState& pour_;
  const std::int64_t& done_;
  std::string blocked_;
};

}  // namespace

Snapshot empty_pour_box(const Protocol& protocol) {
  Snapshot s;
  const double floor_z = protocol.scene.walls.z_lower;
  const double d_max = protocol.scene.particles.diameter * (1 + protocol.scene.particles.polydispersity);
  s.box = Box::from_lammps(0, protocol.initial.box_xy[0], 0, protocol.initial.box_xy[1], floor_z, floor_z + d_max,
                           0, 0, 0, "the empty box of [initial] box_xy");
  s.periodic = {true, true, false};
  return s;
}

double bed_height(const RunState& s, double floor_z) {
  const Particles& p = s.snapshot.particles;
  double top = floor_z;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool resting = (i < s.forces.contacts.size() && s.forces.contacts[i] > 0) || touches_floor(p, i, floor_z);
    if (resting) top = std::max(top, p.position[3 * i + 2] + p.radius[i]);
  }
  return top - floor_z;
}

std::unique_ptr<StepHooks> make_pour_hooks(const StageSpec& stage, const Scene& scene, std::uint64_t seed,
                                           PourState& pour, const std::int64_t& done, RunState& state) {
  auto h = std::make_unique<PourHooks>(stage, scene, seed, pour, done);
  h->setup(state);
  return h;
}

}  // namespace jampack::sim
