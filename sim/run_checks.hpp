// The checks a `jampack run` makes before any dynamics (and before the gate, and before any file of
// its directory changes): each refuses a case that would certainly fail later, with the case
// file, the key and the value that would work.
#pragma once
#include "core/contact_forces.hpp"
#include <string>
#include <vector>

#include "core/contact_params.hpp"
#include "core/particles.hpp"
#include "core/protocol.hpp"

namespace jampack::sim {

// [run] dt against the velocity-Verlet stability limit of the lightest sphere of `particles`
// (pair modes, and wall modes when the scene has walls): InputError naming `case_file`, the mode,
// the sphere (id, mass, radius) of `source` and the limit.
// A state written with its springs and forces must continue under the scene it was computed in:
// `written` is its Snapshot::scene_parameters (describe_scene), `scene` the one it is continued
// under. InputError naming `what` (the state's file) and the first line that differs.
void check_same_scene(const std::string& written, const Scene& scene, const std::string& what,
                      const std::string& case_file, const std::string& remedy);

void check_time_step(const Scene& scene, const Particles& particles, const std::vector<double>& mass,
                     const std::string& case_file, const std::string& source);

// The fast kernel's cell list needs every perpendicular box width >= 2 (2 R_max + skin): the box
// `width` wide now, and (compress) n spheres of total volume `sphere_volume` packed into a cube at
// phi = 0.74, the densest packing of equal spheres. InputError naming `case_file`, the smallest N.
void check_list_fits(std::size_t n, double sphere_volume, double r_max, double width, double skin, bool compress,
                     const std::string& case_file);

// What the protocol will ask of the state, checked on the first state:
//  * the fast kernel's cell list needs every perpendicular box width >= 2 (2 R_max + skin), now and
//    when a compress stage has packed the spheres (at phi = 0.74, the densest packing of equal
//    spheres, the box is at its smallest);
//  * --max-overlap above the mean contact overlap a packing at a compress stage's pressure
//    carries: f = pi d^2 P / (Z phi) per contact from P = Z phi f / (pi d^2), with Z phi <= 6 *
//    0.74; overlap f / k_n against the smallest radius (a lower bound, so nothing feasible is
//    refused);
//  * a relax stage's viscous step: dt < 2 m_min / gamma (the lightest sphere's velocity would
//    otherwise grow by |1 - gamma dt / m| > 1 per step).
// InputError naming the case file (or `skin_option` / `overlap_option`) and what would work.
void check_run_feasible(const Protocol& protocol, const Snapshot& first, const std::vector<double>& mass,
                        double skin, bool fast_kernel, double max_overlap, const std::string& case_file);

// Refuses forces that are not finite before they are used or written: two centres at the same
// point (the contact normal r_ij / |r_ij| is 0/0) are an InputError naming both ids and `input`;
// any other non-finite force, torque or virial a NumericalError naming the particle.
void check_forces_finite(const Snapshot& s, const ContactForces& f, const std::string& input);

}  // namespace jampack::sim
