// The LAMMPS deck of a pour protocol (core/io/lammps_deck.hpp; sim/pour.hpp is the jampack
// stage it stands for): the same scene (pair_style granular, fix wall/gran on the floor, fix
// gravity) and the same insertion rule, in LAMMPS's own random numbers: per batch, a layer
// `layer` thick starting drop_height above the highest sphere top (compute reduce max of z +
// radius), filled by fix pour (at rest, diameters uniform in d (1 +- p)) until the batch is
// complete (fix pour of 29Sep2021 may place fewer than asked: it is re-issued, up to 20 times),
// then run until the batch has fallen clear of its layer (fix halt), or insert_every steps; after
// the last batch until KE_trans / N < settle_ke; max_steps ends the stage, between batches too
// (a batch whose fix pour needed k re-issues ends it up to k steps late: each is a `run 1`).
// Notes on this LAMMPS: create_atoms random has no overlap keyword yet (hence fix pour); `atom_modify
// map array` with fix pour re-issued crashes at the fifth insertion (heap corruption in the
// binning), `map hash` does not.
#include <fmt/format.h>

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/io/lammps_deck.hpp"

namespace jampack::io {

std::string lammps_pour_deck(const Protocol& protocol, const std::string& case_name, const DeckOptions& o,
                             const std::string& version) {
  const Scene& sc = protocol.scene;
  const ParticleParams& pp = sc.particles;
  const double d = pp.diameter, p = pp.polydispersity, d_max = d * (1 + p), r_max = 0.5 * d_max;
  const double Lx = protocol.initial.box_xy[0], Ly = protocol.initial.box_xy[1], floor_z = sc.walls.z_lower;
  const double g = -sc.gravity[2];
  std::int64_t n_all = 0;
  double drop_max = 0, layer_max = 0;
  for (const StageSpec& s : protocol.stages) {
    n_all += s.pour_n;
    drop_max = std::max(drop_max, s.drop_height);
    layer_max = std::max(layer_max, s.layer);
  }
  // The box's top: above any layer the run can need (the bed at packing fraction 0.5, generous).
  const double top = floor_z + static_cast<double>(n_all) * M_PI / 6 * d_max * d_max * d_max / (0.5 * Lx * Ly) +
                     drop_max + layer_max + 4 * d_max;
  std::string t = fmt::format(
      "# LAMMPS deck of the jampack pour {} (jampack {} export lammps): the same scene and insertion rule\n"
      "# (a layer drop_height above the bed's top, filled at rest; the next batch once the last has fallen\n"
      "# clear of its layer), in LAMMPS's random numbers: the same distribution, not the same spheres.\n"
      "# Run: lmp -in in.lammps\n\n"
      "units           lj\natom_style      sphere\ndimension       3\nboundary        p p f\n"
      "newton          off\ncomm_modify     vel yes\n"
      "atom_modify     map hash   # (map array with fix pour re-issued corrupts the heap in 29Sep2021)\n"
      "region          jp_box block {} {} {} {} {} {}\ncreate_box      1 jp_box\n",
      case_name, version, 0.0, Lx, 0.0, Ly, floor_z, top);
  t += fmt::format("pair_style      granular\npair_coeff      * * {}\n", granular_pair_coeff(sc.interaction));
  t += fmt::format("fix             jp_floor all wall/gran granular {} zplane {} NULL\n",
                   granular_pair_coeff(sc.walls.law), floor_z);
  t += fmt::format("fix             jp_g all gravity {} vector 0 0 -1\n", g);
  t += fmt::format("neighbor        {} bin\nneigh_modify    delay 0 every 1 check yes\ntimestep        {}\n\n", o.skin,
                   sc.dt);
  t += "compute         jp_ke all ke\n"
       "variable        jp_keper equal c_jp_ke/(atoms+(atoms==0))\n"
       "compute         jp_radius all property/atom radius\n"
       "variable        jp_ztop atom z+c_jp_radius\n"
       "compute         jp_top all reduce max v_jp_ztop\n"
       "group           jp_new empty\n"
       "compute         jp_newtop jp_new reduce max v_jp_ztop\n"
       "thermo_style    custom step atoms v_jp_keper c_jp_top\n"
       "thermo_modify   norm no format float %.17g\n";
  t += fmt::format("thermo          {}\nfix             jp_nve all nve/sphere\n", protocol.output.thermo_every);
  const std::string diam = p > 0 ? fmt::format("diam range {} {}", d * (1 - p), d * (1 + p)) : fmt::format("diam one {}", d);
  const std::uint64_t seed = 1 + protocol.seed % 899999;
  int index = 1;
  for (const StageSpec& s : protocol.stages) {
    const std::int64_t batches = (s.pour_n + s.batch - 1) / s.batch;
    t += fmt::format(
        "\n# ---- {0} ----\nreset_timestep  0\n"
        "variable        jp_n0 equal $(count(all))\n"
        "variable        jp_batch loop {1}\n"
        "label           jp_loop{2}\n"
        "run             0 post no\n"
        // the layer above the highest sphere top (the floor in an empty box); centres R_max inside it
        "variable        jp_zb equal $((atoms>0)*c_jp_top+(atoms==0)*{3}+{4})\n"
        "region          jp_layer block EDGE EDGE EDGE EDGE $(v_jp_zb+{5}) $(v_jp_zb+{6}) units box\n"
        // the box's top raised to the layer's, as jampack does (a layer above a batch still falling
        // climbs faster than the bed, past any fixed box: fix pour refuses a region outside it)
        "change_box      all z final {3} $((zhi>v_jp_zb+{12})*zhi+(zhi<=v_jp_zb+{12})*(v_jp_zb+{12})) units box\n"
        "variable        jp_before equal $(count(all))\n"
        "variable        jp_target equal $(v_jp_n0+(v_jp_batch*{7}<{8})*v_jp_batch*{7}+(v_jp_batch*{7}>={8})*{8})\n"
        "variable        jp_try loop 20\n"
        "label           jp_fill{2}\n"
        "variable        jp_m equal $(v_jp_target-count(all))\n"
        "fix             jp_pour all pour ${{jp_m}} 1 $({9}+1000*v_jp_batch+v_jp_try) region jp_layer {10} dens {11} {11} "
        "vol 0.3 1000 vel 0.0 0.0 0.0 0.0 0.0\n"
        "run             1 post no\n"
        "unfix           jp_pour\n"
        "if              \"$(count(all)) < ${{jp_target}}\" then \"next jp_try\" \"jump SELF jp_fill{2}\"\n"
        "variable        jp_try delete\n"
        "region          jp_layer delete\n"
        "group           jp_new clear\n"
        "group           jp_new id > ${{jp_before}}\n",
        s.label, batches, index, floor_z, s.drop_height, r_max, s.layer - r_max, s.batch, s.pour_n, seed, diam,
        pp.density, s.layer);
    if (s.insert_every > 0)
      // max(step, min(step - 1 + insert_every, max_steps)): never past max_steps, never behind the
      // current step (a run `upto` an earlier step is refused); the 2021 formulas have no
      // two-argument min or max, hence the comparisons
      t += fmt::format("run             $((step>({0}))*step+(step<=({0}))*({0})) upto post no\n",
                       fmt::format("((step-1+{0})<{1})*(step-1+{0})+((step-1+{0})>={1})*{1}", s.insert_every, s.max_steps));
    else
      t += fmt::format(
          "variable        jp_clear equal (c_jp_newtop<v_jp_zb)\n"
          "fix             jp_halt all halt 1 v_jp_clear > 0.5 error continue\n"
          "run             $((step>{0})*step+(step<={0})*{0}) upto post no\n"  // max(step, max_steps)
          "unfix           jp_halt\n",
          s.max_steps);
    // max_steps ends the stage between batches too (as jampack's stage ends at its step), else
    // the next batch's insertion runs would pass it and its `run upto` would be refused.
    t += fmt::format(
        "if              \"$(step) >= {3}\" then \"jump SELF jp_end{0}\"\n"
        "next            jp_batch\n"
        "jump            SELF jp_loop{0}\n"
        "variable        jp_settled equal (v_jp_keper<{1})\n"
        "fix             jp_halt all halt {2} v_jp_settled > 0.5 error continue\n"
        "run             {3} upto\n"
        "unfix           jp_halt\n"
        "label           jp_end{0}\n"
        "variable        jp_batch delete\n",
        index, s.settle_ke, s.check_every, s.max_steps);
    ++index;
  }
  t += fmt::format("\nwrite_data      {}\n", o.final_data);
  return t;
}

}  // namespace jampack::io
