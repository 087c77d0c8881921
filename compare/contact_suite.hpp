// The contact gate's suite, as `jampack compare contacts` (without --case) and its CTest run it:
//   1. one force evaluation from zero springs, every standard law on both dense random
//      configurations (gate_config 0 and 1);
//   2. the same for a bed between a floor and a ceiling with frictional walls and gravity;
//   3. trajectories under sim::Run: a hot flow for `steps` steps with every law, a 10^4-step damped
//      relaxation and a walls-and-gravity run (`steps` steps) with all friction slots.
// Each row carries its comparison and the verdict against the tolerances; the caller prints.
#pragma once
#include <functional>
#include <string>

#include "compare/contacts_compare.hpp"

namespace jampack::compare {

struct ContactSuiteRow {
  enum class Part { forces, wall_forces, trajectory };
  Part part = Part::forces;
  std::string name;                 // the law; a trajectory's "hot flow, <law>" etc.
  std::string configuration;        // forces: gate_config_name (empty otherwise)
  ContactComparison forces;         // parts forces, wall_forces
  TrajectoryComparison trajectory;  // part trajectory
  long steps = 0;                   // part trajectory
  bool passed = false;
};

// The wall part's sample, in words (for the section header).
inline constexpr const char* contact_suite_wall_sample = "200 spheres, phi 0.55, tilt 0.3, periodic in x and y only";

// Runs the suite, handing each row to `on_row` as it is done; returns how many failed.
int run_contact_suite(int threads, long steps, const ContactTolerances& tolerances,
                      const std::function<void(const ContactSuiteRow&)>& on_row);

}  // namespace jampack::compare
