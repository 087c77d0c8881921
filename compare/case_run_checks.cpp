#include "compare/case_run_checks.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace jampack::compare {

sim::CaseRunChecks case_run_checks(const ContactTolerances& tolerances) {
  sim::CaseRunChecks checks;
  checks.gate = [tol = tolerances](const sim::SceneLaw& law, const Protocol& protocol, int threads) -> std::string {
    // A case with a shear stage: the gate also shears the sample as its first shear stage does.
    const auto shear_stage = std::find_if(protocol.stages.begin(), protocol.stages.end(),
                                 [](const StageSpec& s) { return s.kind == StageKind::shear; });
    const StageSpec* shear = shear_stage == protocol.stages.end() ? nullptr : &*shear_stage;
    const auto k = check_contact_kernel(law, protocol.scene.particles, protocol.scene.dt, gate_spheres, gate_steps, threads,
                                        true, tol, shear);
    std::string sheared;
    if (k.sheared_box_checked)
      sheared = fmt::format("; and 1000 steps of fix deform {} remap {} to strain {:.2g} ({} flip{}): |dx| <= "
                            "{:.2g}, |dH| <= {:.2g}",
                            name_of(shear->plane), shear->remap == ShearRemap::x ? "x" : "v",
                            k.sheared_box.strain, k.sheared_box.flips, k.sheared_box.flips == 1 ? "" : "s",
                            k.sheared_box.position_error, k.sheared_box.box_error);
    if (k.moving_box_checked)
      return fmt::format("contact-kernel check (300 spheres of this scene, 1000 steps; and 1000 "
                                "steps under nph tri, |dV/V| = {:.2g}): passed; same contacts, |dF| <= "
                                "{:.2g}, |dx| <= {:.2g} diameters, moving box |dx| <= {:.2g}, |dH| <= {:.2g}{} "
                                "(tolerances: force {:.3g}, trajectory {:.3g})",
                                k.moving_box.volume_change, k.forces.force_error,
                                k.trajectory.position_error, k.moving_box.position_error,
                                k.moving_box.box_error, sheared, tol.force, tol.trajectory);
    else  // (a bed between walls: no barostat runs on it)
      return fmt::format("contact-kernel check (300 spheres of this scene between its walls, 1000 steps): "
                                "passed; same contacts, |dF| <= {:.2g}, |dx| <= {:.2g} diameters (tolerances: force "
                                "{:.3g}, trajectory {:.3g})",
                                k.forces.force_error, k.trajectory.position_error, tol.force, tol.trajectory);
  };
  checks.count_touching = [](const Snapshot& s) {
    const TouchingPairs t = count_touching_pairs(s.box, s.particles);
    return sim::TouchingCount{t.touching, t.ambiguous};
  };
  return checks;
}

}  // namespace jampack::compare
