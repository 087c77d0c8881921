// The contact-kernel gate: reference/contacts + reference/walls (all pairs, history maps) against
// fast/contacts + fast/walls (cell + Verlet list), each with the scene's gravity, on the same
// inputs, through sim::SceneForces.
//
// What must agree, and why these tolerances:
//  - the contact set (which pairs touch; contact number per particle): exactly;
//  - forces, torques, virial of one evaluation: within 1e-12 of the largest |value| of that
//    quantity in the configuration. The two kernels evaluate the same expression per pair and
//    differ only in the minimum-image arithmetic (x_i - x_j + H n against H round(H^-1 d)) and
//    in the order of the per-particle sums, both rounding-level (~1e-16 relative per term, a few
//    tens of terms per particle);
//  - trajectories (velocity Verlet, the same steps): positions within 1e-9 diameters, velocities
//    and angular velocities within 1e-9 of their largest value during the run. The per-step
//    difference is rounding (~1e-16), but a many-body granular flow is chaotic and amplifies it:
//    measured on 150 hot dense spheres (rms speed 0.2, phi 0.55) the difference doubles about
//    every 100-150 steps, 1e-16 -> 5e-12 at 1000 steps -> 1e-9 at ~3000 -> 1e-5 at 10^4. So the
//    10^4-step criterion is applied to a dissipative relaxation (over-compressed spheres at rest
//    relaxing under damping, where nearby trajectories converge: 5e-11 after 10^4 steps), and
//    hot flows are compared over 1000 steps. Nothing tighter is meaningful for two codes that
//    sum forces in different orders.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/contact_params.hpp"
#include "compare/moving_box_compare.hpp"
#include "core/particles.hpp"
#include "sim/scene_forces.hpp"

namespace jampack::compare {

struct NamedLaw {
  std::string name;
  InteractionParams law;
};
// Every feature set and damping model: normal only (4 damping models, limit_damping), + sliding
// (history, no history), + rolling, + twisting (sds, marshall), everything.
std::vector<NamedLaw> standard_laws();

// Dense random spheres: volume fraction phi (center distances >= min_separation times the mean
// diameter, so overlaps are large but centres never coincide), diameters uniform in
// d (1 +- polydispersity), a triclinic box with tilt factors `tilt` times the edge (|tilt| <= 1/2),
// velocities and angular velocities normal with rms `speed`, and every third particle moved by a
// random lattice vector (positions not wrapped, as an integrator leaves them).
struct DenseConfigSpec {
  std::size_t n = 200;
  double phi = 0.64;
  double diameter = 1.0;
  double density = 1.9098593171027440;  // unit mass for d = 1
  double polydispersity = 0.0;
  double tilt = 0.0;
  double min_separation = 0.5;
  double speed = 0.1;
  std::uint64_t seed = 1;
  // A bed between flat walls at z = 0 and z = L (the box's z extent): z is not periodic, centres
  // lie at least min_separation d / 2 from each wall, lattice moves are along a and b only.
  bool walls = false;
};
Snapshot dense_random_spheres(const DenseConfigSpec& spec);

// The gate's standard configurations, shared by `jampack compare contacts` and its CTest suite:
// 0: phi 0.55, tilt 0.5, 30 % polydisperse; 1: phi 0.70, tilt -0.45, monodisperse (250 spheres).
DenseConfigSpec gate_config(int k);
std::string gate_config_name(int k);
// The two trajectory cases: 150 hot dense spheres (gate_config(0), rms speed 0.2), chaotic beyond
// ~1000 steps; the same over-compressed to phi 0.70 at rest, a damped relaxation for 10^4 steps.
DenseConfigSpec hot_flow_spec();
DenseConfigSpec relaxation_spec();
// The wall case: 200 spheres, phi 0.55, tilt 0.3, 20 % polydisperse, between walls at z = 0 and
// z = L; and the scene law it runs with: the paper's frictional pair law, frictional walls
// (the same law), gravity -0.05 z (a strong pull, so that it matters within 1000 steps).
DenseConfigSpec wall_config();
sim::SceneLaw wall_scene(const InteractionParams& pair, const Snapshot& bed, bool frictional_walls);

struct ContactComparison {
  std::size_t contacts_reference = 0, contacts_fast = 0;
  std::size_t wall_contacts_reference = 0, wall_contacts_fast = 0;
  bool same_contact_set = false;
  double force_error = 0, torque_error = 0, virial_error = 0;   // relative to the largest value
  double particle_virial_error = 0;      // per-particle virials, relative to the largest entry
  double particle_virial_sum_error = 0;  // |sum_i W_i - W| relative to the largest entry of W
  double seconds_reference = 0, seconds_fast = 0;               // one evaluation
};

// One evaluation from zero history (a first contact step, LAMMPS setup), both kernels.
ContactComparison compare_contact_forces(const Snapshot& s, const std::vector<double>& mass,
                                         const sim::SceneLaw& law, int threads = 0);

struct TrajectoryComparison {
  long steps = 0;
  bool same_contact_sets = true;  // at every step
  double position_error = 0;      // max |dx| / diameter scale
  double velocity_error = 0, omega_error = 0;  // relative to the largest |v|, |w| during the run
  double history_error = 0;       // max |d xi| relative to the largest |xi| at the end
  double seconds_reference = 0, seconds_fast = 0;
  std::size_t list_builds = 0;
};

// `steps` velocity-Verlet steps of both kernels from the same state; `resort_every` > 0 permutes
// the fast run's particle arrays every so many steps (a spatial re-sort; history must follow).
TrajectoryComparison compare_trajectories(const Snapshot& s, const std::vector<double>& mass,
                                          const sim::SceneLaw& law, double dt, long steps,
                                          double skin, int threads = 0, long resort_every = 0);

// The gate's pass criteria, in one place (the reasons for the values: the top of this file). Used
// by check_contact_kernel (so by `jampack nve`), `jampack compare contacts` and the tests.
struct ContactTolerances {
  double force = 1e-12;       // forces, torques, virial: relative to the largest value
  double trajectory = 1e-9;   // positions (diameters), velocities, spins, springs: relative
  // The first criterion an evaluation fails, in words ("" if it passes). `need_walls`: a scene
  // with walls must also have found wall contacts.
  std::string failure(const ContactComparison& c, bool need_walls = false) const;
  std::string failure(const TrajectoryComparison& t) const;
  // Under a moving box: the trajectory criteria for positions and the box matrix, and the box
  // must really have moved (|dV/V| > 1e-6), or the check checked nothing.
  std::string failure(const MovingBoxComparison& m) const;
  bool passed(const ContactComparison& c, bool need_walls = false) const {
    return failure(c, need_walls).empty();
  }
  bool passed(const TrajectoryComparison& t) const { return failure(t).empty(); }
};

// The check the production runs call before they use the fast kernel on a large packing: a few
// hundred dense random spheres built from the scene's parameters, one evaluation and `steps`
// steps compared. A scene with walls is checked on a bed between walls at the sample's z = 0 and
// z = L (with the scene's wall law and gravity). Throws CheckFailed naming the failing quantity
// if the kernels disagree beyond `tolerances` (default ContactTolerances; `jampack run` and `nve`
// take tighter or looser ones from --check-force-tolerance / --check-trajectory-tolerance).
// With moving_box (jampack run), also `steps` steps of both kernels under a Nose-Hoover barostat
// (compare/moving_box_compare.hpp) on the same sample, and with `shear` (a run with a shear stage)
// `steps` more under that stage's fix deform (remap v: the images' velocity shift), through a flip.
struct KernelCheck {
  ContactComparison forces;
  TrajectoryComparison trajectory;
  bool moving_box_checked = false;
  MovingBoxComparison moving_box;
  bool sheared_box_checked = false;
  MovingBoxComparison sheared_box;
};
// The gate's sample and length, as run.log and the README state them: 300 spheres, 1000 steps.
inline constexpr std::size_t gate_spheres = 300;
inline constexpr long gate_steps = 1000;
KernelCheck check_contact_kernel(const sim::SceneLaw& law, const ParticleParams& particles,
                                 double dt, std::size_t n = 300, long steps = 1000,
                                 int threads = 0, bool moving_box = false,
                                 const ContactTolerances& tolerances = {},
                                 const StageSpec* shear = nullptr);

// The audit of a run's contact list (jampack run --audit-contacts N): every pair of a periodic
// packing tested with the exact minimum image (Box::minimum_image), |r_ij| < R_i + R_j. `ambiguous`
// counts the pairs within 1e-12 of touching, which two correct codes may decide differently.
struct TouchingPairs {
  std::size_t touching = 0, ambiguous = 0;
};
TouchingPairs count_touching_pairs(const Box& box, const Particles& particles, int threads = 0);

// Time-step error against run time: the fast kernel integrates the same state to the same time T
// with dt = t_c / f for each factor f, and the error is the largest position difference
// (diameters) from a run at the smallest dt / 16. On a damped relaxation (dense random spheres at
// rest, phi 0.70), where trajectories converge rather than diverge, so the error is the
// integrator's and not chaos.
struct DtErrorRow {
  double dt = 0, dt_over_tc = 0;
  long steps = 0;
  double position_error = 0, velocity_error = 0;
  double seconds = 0;
};
std::vector<DtErrorRow> dt_error_sweep(const InteractionParams& law, double total_time,
                                       const std::vector<double>& tc_factors, std::size_t n = 400,
                                       int threads = 0);

}  // namespace jampack::compare
