// The protocol of a `jampack run` case file: how the first state is made ([initial]), the stages
// run on it in order ([[stage]]) and what is written ([output]), next to the scene
// (core/contact_params.hpp: [interaction], [particles], [run], [walls], [gravity]).
//
//   [run]      seed = integer >= 0 (the random start's generator; default 12345)
//   [initial]  kind = "random": n centres uniform in a periodic cube at packing fraction phi0
//              (overlaps allowed, as LAMMPS create_atoms random), zero velocities and spins;
//              or file = "start.data" (any readable format, relative to the case file's folder),
//              frame = K (default: the last).
//   [[stage]]  kind = "relax": constant volume, fix viscous F -= gamma v (gamma, steps,
//                zero_velocities: then v = omega = 0 at the end, as the paper's deck does;
//                ke_tol > 0: stop once KE_trans / N < ke_tol, tested every check_every steps
//                (default 100), steps being the cap: the paper's "until the kinetic energy vanished");
//              kind = "compress", barostat = "nose_hoover": LAMMPS fix nph/sphere (couple
//                "iso" | "aniso" | "tri", pressure, pdamp, ptemp, pchain, ploop, drag, mtk);
//                barostat = "berendsen": fix press/berendsen (couple "iso" | "aniso", pdamp,
//                modulus); both stop when the translational KE per particle < ke_tol and the
//                stress deviation < p_tol over the components the barostat controls (tri:
//                ||sigma - P I||_F / P; aniso: the normal stresses; iso: |tr(sigma)/3 - P| / P),
//                tested every check_every steps, or at max_steps.
//                ke_of = "all" (default, the deck's rule: KE_trans / N) or "non_rattlers": the
//                KE per particle of those with at least rattler_min_contacts contacts (a rattler
//                in free flight keeps its KE until it next meets its cage, which at low P can
//                take longer than the backbone takes to come to rest).
//              kind = "shear": LAMMPS fix deform PLANE erate RATE remap x|v flip yes|no
//                (sim/shear.hpp): plane "xy" | "xz" | "yz" (the tilt that grows; the gradient
//                direction is y, z, z), rate (engineering shear rate, 1/time: d(tilt)/dt = rate
//                L_grad with L_grad the gradient length at the stage start), strain (> 0: the stage
//                runs strain / (|rate| dt) steps, rounded), remap "x" (positions mapped affinely
//                with the box every step) or "v" (Lees-Edwards: an image across the gradient
//                boundary moves with the box velocity), flip (default true), normal "volume" (box
//                lengths fixed) or "pressure" (the gradient length barostatted to `pressure` as
//                fix nph/sphere y|z beside fix deform, with pdamp, ptemp, pchain, ploop, drag,
//                mtk as the compress stage; the tilts are not scaled: scalexy/xz/yz no).
//              kind = "pour" (sim/pour.hpp; with [initial] kind = "empty", box_xy = [Lx, Ly], a
//                [walls] zlo floor and a downward [gravity]): n spheres in batches of `batch`,
//                each placed without overlap, at rest, in a layer `layer` thick (default 4
//                diameters) starting drop_height above the bed's top; insert_every steps apart
//                (0: once the last batch has fallen clear of its layer); after the last,
//                until KE_trans / N < settle_ke (every check_every steps; a sphere alone on the
//                floor counts 1/2 m v_z^2 only: sim/stages.cpp) or max_steps.
//   [output]   thermo_every, snapshots = [steps within compress and shear stages], stage_end_snapshots
//              (true: also a frame at the end of every stage, relax included: e.g. the state right
//              after overlap removal), checkpoint_every_steps, checkpoint_every_minutes,
//              rattler_min_contacts.
// Every error names the file, the table (for a stage "[stage 2 (compress)]"), the key and the
// allowed range. Units: the scene's (sigma = m = k_n = 1 in the paper's cases).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/contact_params.hpp"

namespace jampack {

struct InitialSpec {
  enum class Kind { random, file, empty } kind = Kind::random;
  std::array<double, 2> box_xy{};  // empty: the lateral periodic lengths (a pour fills the box)
  std::int64_t n = 0;     // random: number of spheres
  double phi0 = 0;        // random: packing fraction of the cube
  std::string file;       // file: path (already resolved against the case file's folder)
  long frame = -1;        // file: frame index (negative from the end)
};

enum class StageKind { relax, compress, shear, pour };
// The shear plane of a shear stage: which tilt grows (LAMMPS fix deform xy / xz / yz).
enum class ShearPlane { xy, xz, yz };
enum class ShearRemap { x, v };
enum class ShearNormal { volume, pressure };
enum class Barostat { nose_hoover, berendsen };
// Which box degrees of freedom a barostat moves (LAMMPS fix nh / press/berendsen keywords):
// iso = one dilation from the mean diagonal pressure; aniso = the three lengths each from its own
// diagonal component; tri = aniso plus the three tilts driven to zero shear stress.
enum class Couple { iso, aniso, tri };
// Whose translational KE the compress stop rule measures.
enum class KineticMeasure { all, non_rattlers };

struct StageSpec {
  StageKind kind = StageKind::relax;
  std::string label;  // "stage 2 (compress)", as errors and run.log name it
  // relax
  double gamma = 0;             // viscous coefficient, force / velocity (mass / time)
  std::int64_t steps = 0;
  bool zero_velocities = false;
  // compress
  Barostat barostat = Barostat::nose_hoover;
  Couple couple = Couple::tri;
  double pressure = 0;          // target P (stress units, k/sigma)
  double pdamp = 0;             // barostat period (time); Berendsen: relaxation time
  double ptemp = 0;             // nose_hoover: temperature that sets the barostat mass
  int pchain = 0;               // nose_hoover: length of the barostat's thermostat chain
  int ploop = 1;                // nose_hoover: sub-cycles of that chain (divides the drag)
  double drag = 0;              // nose_hoover: LAMMPS drag factor
  bool mtk = true;              // nose_hoover: Martyna-Tobias-Klein correction terms
  double modulus = 10;          // berendsen: bulk modulus B (stress units)
  double ke_tol = 0, p_tol = 0; // stop: KE_trans / N < ke_tol and the stress deviation < p_tol
  KineticMeasure ke_of = KineticMeasure::all;  // N and KE_trans of all or of the non-rattlers
  std::int64_t check_every = 1000;
  std::int64_t max_steps = 0;
  // shear (the barostat keys above serve normal = "pressure"; couple is then aniso on one axis)
  ShearPlane plane = ShearPlane::xz;
  double rate = 0;              // engineering shear rate, 1/time (either sign)
  double strain = 0;            // |tilt change| / L_grad at which the stage ends (> 0)
  ShearRemap remap = ShearRemap::x;
  bool flip = true;
  ShearNormal normal = ShearNormal::volume;
  // The Voigt slot of the growing tilt (3 yz, 4 xz, 5 xy, as LAMMPS h[]), the axis of its
  // gradient (1 for xy, 2 for xz and yz) and the axis it shears along (0 for xy, xz; 1 for yz).
  int tilt_slot() const { return plane == ShearPlane::xy ? 5 : plane == ShearPlane::xz ? 4 : 3; }
  int gradient_axis() const { return plane == ShearPlane::xy ? 1 : 2; }
  int flow_axis() const { return plane == ShearPlane::yz ? 1 : 0; }
  // pour (sim/pour.hpp): spheres to deposit in all, per insertion, the insertion layer's height
  // above the bed's top and its thickness, steps between insertions (0: when the last batch has
  // fallen clear of its layer), and the settling rule after the last batch (KE_trans / N <
  // settle_ke, tested every check_every steps; max_steps the cap).
  std::int64_t pour_n = 0, batch = 0, insert_every = 0;
  double drop_height = 0, layer = 0, settle_ke = 0;
  // The steps a shear stage (or the cap of a compress or pour stage, the steps of a relax stage) runs.
  std::int64_t stage_steps() const {
    return kind == StageKind::compress || kind == StageKind::pour ? max_steps : steps;
  }
};

struct OutputSpec {
  std::int64_t thermo_every = 10000;
  std::vector<std::int64_t> snapshots;  // steps within compress and shear stages (ascending)
  bool stage_end_snapshots = false;      // a frame at the last step of every stage too
  std::int64_t checkpoint_every_steps = 0;   // 0: only at the end and on a signal
  double checkpoint_every_minutes = 30;      // 0: no wall-clock checkpoints
  // A particle with fewer contacts is a rattler (one pass). Default: 4 (the deck's rule) without
  // rolling resistance; 2 with it (isostatic Z is 2 there, and "fewer than 4" would flag most).
  int rattler_min_contacts = 4;
};

struct Protocol {
  Scene scene;
  std::uint64_t seed = 12345;
  InitialSpec initial;
  std::vector<StageSpec> stages;
  OutputSpec output;
  std::string case_text;  // the case file's bytes as read (run.log, a checkpoint's identity)
};

// Reads the whole case file, once (read_scene plus the tables above); InputError on any problem.
Protocol read_protocol(const std::string& path);

// Whether a compress stage uses couple = "tri": the box is then triclinic from the start (its data
// files declare the xy xz yz line, the deck's region a prism), even while the tilts are zero.
bool has_triclinic_stage(const Protocol& protocol);
// Whether some stage is a shear stage (thermo.csv then has a strain column), a pour stage (columns
// n_inserted and bed_height).
bool has_shear_stage(const Protocol& protocol);
bool has_pour_stage(const Protocol& protocol);

const char* name_of(StageKind k);
const char* name_of(Barostat b);
const char* name_of(Couple c);
const char* name_of(ShearPlane p);

}  // namespace jampack
