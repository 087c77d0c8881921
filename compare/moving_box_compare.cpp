#include "compare/moving_box_compare.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "core/protocol.hpp"
#include "sim/kinetic.hpp"
#include "sim/run.hpp"
#include "sim/stages.hpp"

namespace jampack::compare {

MovingBoxComparison compare_moving_box(const Snapshot& s, const std::vector<double>& mass,
                                       const sim::SceneLaw& law, double dt, long steps,
                                       double skin, int threads, const StageSpec* shear) {
  MovingBoxComparison c;
  c.steps = steps;
  sim::RunState ref{s, mass, {}}, fast{s, mass, {}};
  sim::Run run_ref(law, dt, "reference", skin, threads, ref);
  sim::Run run_fast(law, dt, "fast", skin, threads, fast);
  // The stage: half the initial pressure, so that the box expands while the contacts change.
  run_ref.setup();
  const sim::KineticSums k = sim::kinetic_sums(ref.snapshot.particles, ref.mass, true);
  const double p0 = sim::stress_tensor(ref.snapshot.box, k.tensor, ref.forces.virial).trace() / 3;
  StageSpec stage;
  stage.kind = StageKind::compress;
  stage.barostat = Barostat::nose_hoover;
  stage.couple = Couple::tri;
  stage.pressure = 0.5 * std::fabs(p0);
  stage.pdamp = 100 * dt;
  // The barostat mass W = (N+1) ptemp pdamp^2 from ptemp = 10 |P0| V / N: the pressure mismatch
  // strains the box by ~ (P0/2) V pdamp^2 / (2 W) = 2.5 % over one pdamp.
  stage.ptemp = 10 * std::fabs(p0) * ref.snapshot.box.volume() / static_cast<double>(s.particles.size());
  stage.drag = 0.2;
  if (shear) {
    // The shear stage's deformation at the gate's rate (strain 0.7 in `steps`: a flip), with the
    // barostat above on the gradient length for normal = "pressure".
    const StageSpec nph = stage;
    stage = *shear;
    stage.steps = steps;
    stage.strain = 0.7;
    // (towards the side the sample's tilt already leans to: the tilt passes half its length)
    const double tilt0 = ref.snapshot.box.matrix()(stage.flow_axis(), stage.gradient_axis());
    stage.rate = std::copysign(stage.strain / (static_cast<double>(steps) * dt), tilt0 != 0 ? tilt0 : shear->rate);
    stage.flip = true;
    if (stage.normal == ShearNormal::pressure) {
      stage.pressure = nph.pressure;
      stage.pdamp = nph.pdamp;
      stage.ptemp = nph.ptemp;
      stage.drag = nph.drag;
      stage.pchain = 0;
      stage.ploop = 1;
    }
  }
  sim::ProtocolPosition pos_ref, pos_fast;
  auto hooks_ref = sim::make_stage_hooks(stage, dt, pos_ref, ref);
  auto hooks_fast = sim::make_stage_hooks(stage, dt, pos_fast, fast);
  run_ref.setup(hooks_ref.get());
  run_fast.setup(hooks_fast.get());
  const double v0 = ref.snapshot.box.volume();
  auto same_contacts = [&] {
    std::map<std::int64_t, int> by_id;
    const Particles& pr = ref.snapshot.particles;
    for (std::size_t i = 0; i < pr.size(); ++i) by_id[pr.id[i]] = ref.forces.contacts[i];
    const Particles& pf = fast.snapshot.particles;
    for (std::size_t i = 0; i < pf.size(); ++i)
      if (by_id.at(pf.id[i]) != fast.forces.contacts[i]) return false;
    return true;
  };
  c.same_contact_sets = same_contacts();
  for (long step = 0; step < steps; ++step) {
    const double tilt_before = ref.snapshot.box.matrix()(stage.flow_axis(), stage.gradient_axis());
    run_ref.step(hooks_ref.get());
    run_fast.step(hooks_fast.get());
    pos_ref.stage_step = pos_fast.stage_step = step + 1;
    c.same_contact_sets = c.same_contact_sets && same_contacts();
    const double tilt_after = ref.snapshot.box.matrix()(stage.flow_axis(), stage.gradient_axis());
    if (shear && std::fabs(tilt_after - tilt_before) > 0.25 * ref.snapshot.box.matrix()(stage.flow_axis(), stage.flow_axis()))
      ++c.flips;
  }
  if (shear) c.strain = sim::shear_strain(stage, pos_ref.shear, steps);
  // Positions by id (the fast run re-sorts its particles at list builds).
  std::map<std::int64_t, std::size_t> index;
  const Particles& pf = fast.snapshot.particles;
  for (std::size_t i = 0; i < pf.size(); ++i) index[pf.id[i]] = i;
  const Particles& pr = ref.snapshot.particles;
  double dx = 0;
  for (std::size_t i = 0; i < pr.size(); ++i)
    for (int a = 0; a < 3; ++a)
      dx = std::max(dx, std::fabs(pr.position[3 * i + a] - pf.position[3 * index.at(pr.id[i]) + a]));
  const double size = 2 * *std::max_element(pr.radius.begin(), pr.radius.end());
  c.position_error = dx / size;
  const Eigen::Matrix3d& Hr = ref.snapshot.box.matrix();
  c.box_error = (Hr - fast.snapshot.box.matrix()).cwiseAbs().maxCoeff() / Hr.cwiseAbs().maxCoeff();
  c.volume_change = std::fabs(ref.snapshot.box.volume() / v0 - 1);
  return c;
}

}  // namespace jampack::compare
