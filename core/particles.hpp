// Particle state as a structure of arrays. Positions are Cartesian in the box's length units.
// Optional arrays are empty when a file did not provide them (check has_*()); when present each has
// one entry per particle (3 per particle for vectors, stored x,y,z interleaved).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/box.hpp"
#include "core/contact_history.hpp"

namespace jampack {

struct Particles {
  std::vector<std::int64_t> id;     // particle ids as in the input (LAMMPS atom-ID)
  std::vector<int> type;            // LAMMPS atom type (1 if the file had none)
  std::vector<double> position;     // x,y,z per particle
  std::vector<double> radius;       // sphere radius (empty: not given)
  std::vector<double> density;      // mass density (LAMMPS atom_style sphere), empty: not given
  std::vector<int> image;           // image flags ix,iy,iz per particle, empty: not given
  std::vector<double> velocity;     // vx,vy,vz per particle, empty: not given
  std::vector<double> omega;        // angular velocity per particle, empty: not given
  std::vector<double> force;        // reserved for the DEM kernels
  std::vector<double> torque;       // reserved for the DEM kernels

  std::size_t size() const { return id.size(); }
  bool has_radius() const { return !radius.empty(); }
  bool has_density() const { return !density.empty(); }
  bool has_image() const { return !image.empty(); }
  bool has_velocity() const { return !velocity.empty(); }
  bool has_omega() const { return !omega.empty(); }
  // Resize the mandatory arrays to n particles (ids 1..n, type 1, positions 0; positions that
  // already hold 3n values are kept).
  void resize(std::size_t n);
  // Throws InputError naming `where` if array sizes disagree or a value is NaN/Inf or a radius is
  // not positive.
  void validate(const std::string& where) const;
};

// Sphere masses 4/3 pi R^3 rho, with rho per particle where the file gave densities (LAMMPS data
// files do) and `default_density` otherwise. Needs radii.
std::vector<double> sphere_masses(const Particles& particles, double default_density);

// Per-particle values a command adds to the particles it writes (jampack coord's n_W8, c_W8): one
// value per particle, integers stored as such when `integer`. Written as extended XYZ properties
// (NAME:I:1 / NAME:R:1) or H5MD elements /particles/all/NAME (int32 / double, [frames][N]); the
// readers do not read them back.
struct ParticleProperty {
  std::string name;
  bool integer = false;
  std::vector<double> values;
};

// One frame: a box, its particles, and where it sits in a trajectory.
struct Snapshot {
  Box box;
  Particles particles;
  std::int64_t step = 0;
  // Frames in the file it was read from, where the reader knew it (H5MD always; dump and extended
  // XYZ when the last frame was read, as by default; 1 for a data file); 0 if not known.
  std::size_t frames_in_file = 0;
  double time = 0.0;
  // Which directions are periodic (LAMMPS 'pp'); a poured bed is periodic in x and y only.
  std::array<bool, 3> periodic{true, true, true};
  // Contact springs of a DEM state (jampack nve writes them; H5MD /jampack/contact_history).
  // Empty for plain configurations: every contact then starts with zero springs.
  std::vector<ContactHistoryRecord> contact_history;
  // Springs of the flat-wall contacts (id_j = 0), H5MD /jampack/wall_history.
  std::vector<ContactHistoryRecord> wall_history;
  // Positions at the fast kernel's last neighbour-list build and its skin (0: none recorded), so
  // that a continued run rebuilds the same list (H5MD /jampack/neighbour_list).
  std::vector<double> list_reference_position;
  double list_skin = 0;
  // Write a LAMMPS data file's tilt line even when the tilts are zero: a box that a `tri`
  // barostat will shear must be triclinic for LAMMPS. Set by the data reader when the file had one.
  bool triclinic_box = false;
  // What a `jampack run` checkpoint holds beyond the particles and springs (stage, counters,
  // barostat variables, the last virial; sim/checkpoint.hpp): named vectors of doubles, H5MD
  // /jampack/run_state/NAME. Empty for every other state.
  std::map<std::string, std::vector<double>> run_state;
  // The contact-law parameters the springs and forces above were computed with
  // (describe_scene(), core/contact_params.hpp; H5MD /jampack@scene), so that a run is not
  // continued under another law. Empty for plain configurations.
  std::string scene_parameters;
  // What identifies the run a checkpoint belongs to (core/io/run_directory.hpp RunIdentity): the
  // case file's text when the run started (H5MD /jampack@run_case) and the checksum of its
  // [initial] file (/jampack@run_initial; empty for a random start). Empty for every other state.
  std::string run_case;
  std::string run_initial;
  // Extra per-particle values to write with the particles (never filled by a reader).
  std::vector<ParticleProperty> properties;
  // "key = value" lines of what the reader did beyond filling the fields above (extended XYZ: a
  // Lattice rotated into LAMMPS form, the species symbol of each type), for the provenance of
  // whatever is computed from it (Provenance::set_input).
  std::vector<std::string> reader_notes;
};

}  // namespace jampack
