// The gate under a moving box (jampack run's compress stages): both contact kernels integrate
// the same sample under the same Nose-Hoover barostat (LAMMPS fix nph/sphere tri), in lockstep,
// so that the fast kernel's neighbour list -- kept across box changes with the affinely carried
// displacement test (fast/contacts.hpp) -- is checked against the reference's all-pairs search
// at every step: the same contact sets at every step, then positions (in diameters) and the box
// matrix (relative) to ContactTolerances::trajectory.
//
// With a shear stage (jampack run of a case that has one), the same lockstep under that stage's
// fix deform instead: its plane, remap (v: the images' velocity shift in both kernels), flip and
// normal (pressure: the barostat of the tri check on the gradient length), at a rate that strains
// the sample by 0.7 within the steps, so that the tilt passes half its box length and the box flips.
#pragma once
#include <vector>

#include "core/particles.hpp"
#include "core/protocol.hpp"
#include "sim/scene_forces.hpp"

namespace jampack::compare {

struct MovingBoxComparison {
  long steps = 0;
  bool same_contact_sets = true;  // at every step
  double position_error = 0;      // max |dx| / largest diameter
  double box_error = 0;           // max |dH| / max |H|
  double volume_change = 0;       // |V_end / V_start - 1| of the reference run: the box moved
  double strain = 0;              // the shear check: the strain reached (0: the nph tri check)
  int flips = 0;                  // the shear check: flips of the box
};

// `steps` steps of nph tri towards half the sample's initial pressure (pdamp = 100 dt, a
// barostat mass that strains the box by a few per cent over pdamp, drag 0.2), from the setup
// forces on.
MovingBoxComparison compare_moving_box(const Snapshot& s, const std::vector<double>& mass,
                                       const sim::SceneLaw& law, double dt, long steps,
                                       double skin, int threads = 0, const StageSpec* shear = nullptr);

}  // namespace jampack::compare
