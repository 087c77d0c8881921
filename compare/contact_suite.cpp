#include "compare/contact_suite.hpp"

#include "core/particles.hpp"

namespace jampack::compare {

int run_contact_suite(int threads, long steps, const ContactTolerances& tol,
                      const std::function<void(const ContactSuiteRow&)>& on_row) {
  const std::vector<NamedLaw> laws = standard_laws();
  int failures = 0;
  auto report = [&](ContactSuiteRow& row) {
    failures += !row.passed;
    on_row(row);
  };
  for (const NamedLaw& named : laws)
    for (int k = 0; k < 2; ++k) {
      const DenseConfigSpec spec = gate_config(k);
      const Snapshot s = dense_random_spheres(spec);
      ContactSuiteRow row;
      row.part = ContactSuiteRow::Part::forces;
      row.name = named.name;
      row.configuration = gate_config_name(k);
      row.forces = compare_contact_forces(s, sphere_masses(s.particles, spec.density), named.law, threads);
      row.passed = tol.passed(row.forces);
      report(row);
    }
  for (const NamedLaw& named : laws) {
    const DenseConfigSpec spec = wall_config();
    const Snapshot s = dense_random_spheres(spec);
    ContactSuiteRow row;
    row.part = ContactSuiteRow::Part::wall_forces;
    row.name = named.name;
    row.forces = compare_contact_forces(s, sphere_masses(s.particles, spec.density),
                                        wall_scene(named.law, s, true), threads);
    row.passed = tol.passed(row.forces, true);
    report(row);
  }
  auto trajectory = [&](const std::string& what, const DenseConfigSpec& spec, const InteractionParams& law,
                        long n_steps, bool walls) {
    const Snapshot s = dense_random_spheres(spec);
    const sim::SceneLaw scene = walls ? wall_scene(law, s, true) : sim::SceneLaw(law);
    ContactSuiteRow row;
    row.part = ContactSuiteRow::Part::trajectory;
    row.name = what;
    row.steps = n_steps;
    row.trajectory = compare_trajectories(s, sphere_masses(s.particles, spec.density), scene, 0.02, n_steps, 0.1,
                                          threads, 0);
    row.passed = tol.passed(row.trajectory);
    report(row);
  };
  const NamedLaw& all = laws.back();
  for (const NamedLaw& named : laws) trajectory("hot flow, " + named.name, hot_flow_spec(), named.law, steps, false);
  trajectory("damped relaxation, " + all.name, relaxation_spec(), all.law, 10000, false);
  trajectory("walls + gravity, " + all.name, wall_config(), all.law, steps, true);
  return failures;
}

}  // namespace jampack::compare
