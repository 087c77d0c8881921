#include "core/io/lammps_deck.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"

namespace jampack::io {

std::string granular_pair_coeff(const InteractionParams& p) {
  std::string s = fmt::format("hooke {} {}", p.kn,
                              p.damping == Damping::coeff_restitution ? p.restitution : p.gamma_n);
  switch (p.tangential) {
    case Tangential::none: s += " tangential linear_nohistory 0 0"; break;
    case Tangential::linear_nohistory:
      s += fmt::format(" tangential linear_nohistory {} {}", p.xgamma_t, p.mu_s);
      break;
    case Tangential::linear_history:
      s += fmt::format(" tangential linear_history {} {} {}", p.kt, p.xgamma_t, p.mu_s);
      break;
  }
  if (p.rolling == Rolling::sds)
    s += fmt::format(" rolling sds {} {} {}", p.k_roll, p.gamma_roll, p.mu_roll);
  if (p.twisting == Twisting::sds)
    s += fmt::format(" twisting sds {} {} {}", p.k_twist, p.gamma_twist, p.mu_twist);
  else if (p.twisting == Twisting::marshall)
    s += " twisting marshall";
  switch (p.damping) {
    case Damping::mass_velocity: s += " damping mass_velocity"; break;
    case Damping::velocity: s += " damping velocity"; break;
    case Damping::viscoelastic: s += " damping viscoelastic"; break;
    case Damping::coeff_restitution: s += " damping coeff_restitution"; break;
  }
  if (p.limit_damping) s += " limit_damping";
  return s;
}

std::string lammps_deck(const Protocol& protocol, const std::string& case_name,
                        const DeckOptions& o, const std::string& version) {
  const Scene& sc = protocol.scene;
  if (sc.walls.any() || sc.has_gravity())
    throw InputError(fmt::format("{}: the deck export covers periodic protocols only", case_name));
  std::string d = fmt::format(
      "# LAMMPS deck of the jampack protocol {} (jampack {} export lammps).\n"
      "# Run: lmp -in in.lammps   or   mpirun -np 4 lmp -in in.lammps\n"
      "# Stages: as [[stage]] of the case file; each ends as jampack's does (steps, or fix halt\n"
      "# on KE_trans/N < ke_tol and ||sigma - P I||_F/P < p_tol with sigma from temp/sphere).\n\n",
      case_name, version);
  d += "units           lj\natom_style      sphere\ndimension       3\nboundary        p p p\n"
       "newton          off\ncomm_modify     vel yes\natom_modify     map array\n";
  d += fmt::format("read_data       {}\n\n", o.data_file);
  d += fmt::format("pair_style      granular\npair_coeff      * * {}\n", granular_pair_coeff(sc.interaction));
  d += fmt::format("neighbor        {} bin\nneigh_modify    delay 0 every 1 check yes\ntimestep        {}\n\n",
                   o.skin, sc.dt);
  // Diagnostics as jampack's thermo.csv measures them.
  d += "compute         jp_temp all temp/sphere\n"
       "compute         jp_press all pressure jp_temp\n"
       "compute         jp_ke all ke\n"
       "compute         jp_erot all erotate/sphere\n"
       "variable        jp_keper equal c_jp_ke/atoms\n"
       "variable        jp_rotper equal c_jp_erot/atoms\n"
       "variable        jp_phi equal atoms*PI/6.0/vol\n";
  d += fmt::format("thermo_style    custom step time v_jp_keper v_jp_rotper c_jp_press[1] c_jp_press[2] "
                   "c_jp_press[3] c_jp_press[4] c_jp_press[5] c_jp_press[6] vol v_jp_phi lx ly lz xy xz yz\n"
                   "thermo_modify   norm no format float %.17g\nthermo          {}\n",
                   protocol.output.thermo_every);
  int index = 1;
  for (const StageSpec& s : protocol.stages) {
    d += fmt::format("\n# ---- {} ----\nreset_timestep  0\n", s.label);
    if (s.kind == StageKind::relax) {
      d += "fix             jp_nve all nve/sphere\n";
      if (s.gamma > 0) d += fmt::format("fix             jp_visc all viscous {}\n", s.gamma);
      d += fmt::format("run             {}\n", s.steps);
      if (s.gamma > 0) d += "unfix           jp_visc\n";
      d += "unfix           jp_nve\n";
      if (s.zero_velocities)
        d += "velocity        all set 0.0 0.0 0.0\nset             group all omega 0.0 0.0 0.0\n";
    } else {
      if (s.barostat == Barostat::nose_hoover) {
        d += fmt::format("fix             jp_baro all nph/sphere {} {} {} {} ptemp {} pchain {} ploop {} "
                         "drag {} mtk {}\n",
                         name_of(s.couple), s.pressure, s.pressure, s.pdamp, s.ptemp, s.pchain,
                         s.ploop, s.drag, s.mtk ? "yes" : "no");
      } else {
        d += "fix             jp_nve all nve/sphere\n";
        d += fmt::format("fix             jp_baro all press/berendsen {} {} {} {} modulus {}\n",
                         name_of(s.couple), s.pressure, s.pressure, s.pdamp, s.modulus);
      }
      const std::string P = fmt::format("{}", s.pressure);
      d += fmt::format(
          "variable        jp_pdev{0} equal sqrt((c_jp_press[1]-{1})^2+(c_jp_press[2]-{1})^2+"
          "(c_jp_press[3]-{1})^2+2*(c_jp_press[4]^2+c_jp_press[5]^2+c_jp_press[6]^2))/{1}\n"
          "variable        jp_done{0} equal (v_jp_keper<{2})&&(v_jp_pdev{0}<{3})\n"
          "fix             jp_halt all halt {4} v_jp_done{0} > 0.5 error continue\n"
          "run             {5}\n"
          "unfix           jp_halt\nunfix           jp_baro\n",
          index, P, s.ke_tol, s.p_tol, s.check_every, s.max_steps);
      if (s.barostat == Barostat::berendsen) d += "unfix           jp_nve\n";
    }
    ++index;
  }
  d += fmt::format("\nwrite_data      {}\n", o.final_data);
  return d;
}

}  // namespace jampack::io
