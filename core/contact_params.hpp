// Parameters of the granular contact law, shared by reference/ and fast/ contact kernels (issue 3),
// with the closed forms derived from them. The words are those of LAMMPS `pair_style granular`
// (2022-01-06, the Debian `lammps` package; dem-model.md §1) so that a case file reads like the
// pair_style line it reproduces. Units are the input's: LAMMPS reduced units sigma = m = k_n = 1
// in the paper's scenes.
//
// Case file (TOML), table [interaction]:
//   kn, damping ("mass_velocity" | "velocity" | "viscoelastic" | "coeff_restitution"),
//   gamma_n (or restitution with coeff_restitution), limit_damping,
//   tangential ("linear_history" | "linear_nohistory" | "none"), kt, xgamma_t, mu_s,
//   rolling ("sds" | "none"), k_roll, gamma_roll, mu_roll,
//   twisting ("sds" | "marshall" | "none"), k_twist, gamma_twist, mu_twist
// tables [particles] (diameter, density) and [run] (dt); optional [walls] (flat z planes, whose
// contact law defaults key by key to [interaction]) and [gravity] (a body force).
// The feature set (which slots are not "none") is fixed here, at load; the kernels are
// instantiated for it and carry nothing for the disabled slots.
#pragma once
#include <string>

namespace jampack {

enum class Damping { mass_velocity, velocity, viscoelastic, coeff_restitution };
enum class Tangential { none, linear_history, linear_nohistory };
enum class Rolling { none, sds };
enum class Twisting { none, sds, marshall };

struct InteractionParams {
  double kn = 1.0;                  // normal stiffness k_n, force/length
  Damping damping = Damping::mass_velocity;
  double gamma_n = 0.5;             // eta_n0: units per damping model (dem-model.md §1.2)
  double restitution = 0.0;         // e, used with coeff_restitution only
  bool limit_damping = false;       // clip the total normal force at >= 0
  Tangential tangential = Tangential::none;
  double kt = 0, xgamma_t = 0, mu_s = 0;
  Rolling rolling = Rolling::none;
  double k_roll = 0, gamma_roll = 0, mu_roll = 0;
  Twisting twisting = Twisting::none;
  double k_twist = 0, gamma_twist = 0, mu_twist = 0;
};

struct ParticleParams {
  double diameter = 1.0;  // sigma; per-particle radii from the input file override it
  double density = 6.0 / 3.14159265358979323846;  // unit mass for sigma = 1
  // Random starts only (jampack run, [initial] kind = "random"): diameters uniform in
  // [d(1-p), d(1+p)]; 0 = monodisperse. The [run] dt is checked against the smallest sphere.
  double polydispersity = 0.0;
  double mass() const;    // pi/6 d^3 rho
};

// Which slots a scene uses; the kernels are templates on it.
struct Features {
  bool tangential = false, tangential_history = false, rolling = false, twisting = false;
  bool operator==(const Features&) const = default;
  bool torque() const { return tangential || rolling || twisting; }  // any slot exerts a torque
  // Any slot keeps a spring between steps (tangential linear_history, rolling sds, twisting sds
  // or marshall): a state of such a scene is complete only with its springs.
  bool springs() const { return tangential_history || rolling || twisting; }
};
Features features_of(const InteractionParams& p);

// Normal viscous coefficient gamma (mass/time) of a pair of effective mass m_eff, for the linear
// damping models: mass_velocity gamma_n m_eff; velocity gamma_n; coeff_restitution
// 2 zeta sqrt(k m_eff) with zeta = -ln e / sqrt(pi^2 + ln^2 e). Throws InputError for
// viscoelastic (gamma depends on the overlap through the contact radius).
double normal_gamma(const InteractionParams& p, double m_eff);

// Linear spring-dashpot m_eff x'' + gamma x' + k x = 0 (dem-model.md §4.1a):
//   omega_0 = sqrt(k/m_eff), zeta = gamma / (2 sqrt(k m_eff)),
//   t_c = pi / (omega_0 sqrt(1 - zeta^2)),  e = exp(-zeta pi / sqrt(1 - zeta^2)),
// all independent of the impact speed. Throws NumericalError if zeta >= 1 (overdamped: no
// rebound).
struct LinearContact {
  double omega_0, zeta, contact_time, restitution;
};
LinearContact linear_contact(double k, double gamma, double m_eff);

// Largest stable velocity-Verlet step for the scene: 2 / omega_max (omega dt < 2 for
// x'' = -omega^2 x) over the modes of a pair of equal spheres of mass m, radius R, I = 2/5 m R^2
// (dem-model.md §4.1d): normal omega^2 = 2 k_n / m; tangential 7 k_t / m (contact-point slip of
// translation and rotation; equal to the normal one at k_t = 2/7 k_n); rolling 5 k_roll / (4 m)
// (R_eff = R/2); twisting 2 k_twist / I. A caged particle with Z contacts oscillates up to
// sqrt(Z) faster: production steps should stay well below this limit (the paper: t_c / 74).
struct StabilityLimit {
  double dt_max;
  std::string mode;
};
StabilityLimit stability_limit(const InteractionParams& p, double mass, double radius);

// Flat walls z = z_lower (particles above it) and z = z_upper (below it), as LAMMPS
// `fix wall/gran granular ... zplane lo hi` (2022-01-06, dem-model.md §3.6): the pair law with
// m_eff = m_i (an infinitely heavy wall), R_eff = R_i, overlap delta = R_i - |dz|, torque levers
// the full radius R_i; each particle interacts with the nearer wall only and has one set of
// springs for the walls. A scene with walls is periodic in x and y only. Wall forces do not enter
// the pair virial (LAMMPS fix wall/gran has none either).
struct WallParams {
  bool lower = false, upper = false;
  double z_lower = 0, z_upper = 0;
  InteractionParams law;
  bool any() const { return lower || upper; }
};

// Stability limit of the wall modes of a sphere (m_eff = m, R_eff = R, I = 2/5 m R^2): normal
// k_n / m, tangential 7 k_t / (2 m), rolling k_roll R^2 / I = 5 k_roll / (2 m), twisting k_tw / I.
StabilityLimit wall_stability_limit(const InteractionParams& wall_law, double mass, double radius);

// Reads [interaction], [particles], [run] and the optional [walls] and [gravity] from a TOML case
// file. Every missing required key, unknown key or value out of range raises InputError naming
// the file, the key and what was expected; a [run] dt beyond stability_limit() (or, with walls,
// wall_stability_limit()) is refused with the limit in the message.
//   [walls]   zlo = z of a floor, zhi = z of a ceiling (at least one); any [interaction] key,
//             overriding the pair law's value for the walls (e.g. tangential = "none" for the
//             paper's frictionless floor).
//   [gravity] acceleration = [gx, gy, gz] (length/time^2): the body force m g on every sphere.
struct Scene {
  InteractionParams interaction;
  ParticleParams particles;
  double dt = 0;
  WallParams walls;
  double gravity[3] = {0, 0, 0};
  bool has_gravity() const { return gravity[0] != 0 || gravity[1] != 0 || gravity[2] != 0; }
};
Scene read_scene(const std::string& path);

// The smaller of stability_limit() and, with walls, wall_stability_limit() for a sphere of this
// mass and radius: the one dt limit of a scene (read_scene checks the smallest sphere the
// [particles] table can make, sim::check_time_step the lightest sphere of a loaded state).
StabilityLimit scene_stability_limit(const Scene& scene, double mass, double radius);

// Every parameter of a scene that enters the dynamics, one "[table] key = value" line each, values
// with 17 significant digits: equal strings mean the same law, dt, walls and gravity. Written
// with a DEM state's springs so that a continued run can check it runs under the same scene.
std::string describe_scene(const Scene& scene);

}  // namespace jampack
