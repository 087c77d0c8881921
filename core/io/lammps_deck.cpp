#include "core/io/lammps_deck.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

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

namespace {

// fix nph/sphere of a Nose-Hoover stage on the box degrees of freedom `dims` (iso | aniso | tri, or
// the one length y | z of a shear stage's normal stress), with `extra` keywords after mtk.
std::string nph_fix(const std::string& dims, const StageSpec& s, const std::string& extra = "") {
  return fmt::format("fix             jp_baro all nph/sphere {0} {1} {1} {2} ptemp {3} pchain {4} ploop {5} "
                     "drag {6} mtk {7}{8}\n",
                     dims, s.pressure, s.pdamp, s.ptemp, s.pchain, s.ploop, s.drag, s.mtk ? "yes" : "no", extra);
}

// The random start placed by LAMMPS (DeckOptions::create_atoms).
std::string create_atoms_lines(const Protocol& protocol, const std::string& case_name) {
  const InitialSpec& init = protocol.initial;
  if (init.kind != InitialSpec::Kind::random)
    throw InputError(fmt::format("{}: [initial] is a file; LAMMPS can place only a random start "
                                 "(kind = \"random\") itself: export without --create-atoms", case_name));
  const ParticleParams& pp = protocol.scene.particles;
  const double p = pp.polydispersity, d = pp.diameter;
  const double volume = static_cast<double>(init.n) * M_PI * d * d * d * (1 + p * p) / 6;
  const double L = std::cbrt(volume / init.phi0);
  const bool triclinic = has_triclinic_stage(protocol);
  const std::uint64_t seed = 1 + protocol.seed % 899999999;
  std::string t = fmt::format(
      "# The random start, placed by LAMMPS: N = {0}, phi0 = {1} (expected; exact for p = 0)\n"
      "region          jp_box {2} 0 {3} 0 {3} 0 {3}{4}\n"
      "create_box      1 jp_box\n"
      "create_atoms    1 random {0} {5} NULL\n",
      init.n, init.phi0, triclinic ? "prism" : "block", L, triclinic ? " 0 0 0" : "", seed);
  if (p > 0)
    t += fmt::format("variable        jp_d atom {0}*(1+{1}*(2*random(0,1,{2})-1))\n"
                     "set             group all diameter v_jp_d\n",
                     d, p, 1 + (seed + 7919) % 899999999);
  else
    t += fmt::format("set             group all diameter {}\n", d);
  t += fmt::format("set             group all density {}\n"
                   "velocity        all set 0.0 0.0 0.0\n"
                   "set             group all omega 0.0 0.0 0.0\n\n",
                   pp.density);
  return t;
}

}  // namespace

std::string lammps_deck(const Protocol& protocol, const std::string& case_name,
                        const DeckOptions& o, const std::string& version) {
  if (has_pour_stage(protocol)) return lammps_pour_deck(protocol, case_name, o, version);
  const Scene& sc = protocol.scene;
  if (sc.walls.any() || sc.has_gravity())
    throw InputError(fmt::format("{}: the deck export covers periodic protocols and pours only", case_name));
  std::string d = fmt::format(
      "# LAMMPS deck of the jampack protocol {} (jampack {} export lammps).\n"
      "# Run: lmp -in in.lammps   or   mpirun -np 4 lmp -in in.lammps\n"
      "# Stages: as [[stage]] of the case file; each ends as jampack's does (steps, or fix halt\n"
      "# on KE_trans/N < ke_tol, N and KE of all particles or of the non-rattlers, and\n"
      "# the stress deviation < p_tol with sigma from temp/sphere: ||sigma - P I||_F/P for tri,\n"
      "# the normal stresses for aniso, the pressure for iso).\n\n",
      case_name, version);
  d += "units           lj\natom_style      sphere\ndimension       3\nboundary        p p p\n"
       "newton          off\ncomm_modify     vel yes\natom_modify     map array\n";
  if (o.create_atoms)
    d += create_atoms_lines(protocol, case_name);
  else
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
       // phi = sum of the spheres' volumes / box volume, for any diameters (polydisperse too)
       "compute         jp_radius all property/atom radius\n"
       "variable        jp_vsphere atom 4.0/3.0*PI*c_jp_radius^3\n"
       "compute         jp_vsum all reduce sum v_jp_vsphere\n"
       "variable        jp_phi equal c_jp_vsum/vol\n";
  // The stop rule of ke_of = "non_rattlers": KE_trans per particle of those with at least
  // rattler_min_contacts contacts (compute contact/atom: overlapping neighbours, as jampack's).
  const bool non_rattler_rule = std::any_of(protocol.stages.begin(), protocol.stages.end(), [](const StageSpec& s) {
    return s.kind == StageKind::compress && s.ke_of == KineticMeasure::non_rattlers;
  });
  if (non_rattler_rule)
    d += fmt::format("compute         jp_cnt all contact/atom\n"
                     "compute         jp_kea all ke/atom\n"
                     "variable        jp_isnr atom c_jp_cnt>={}\n"
                     "variable        jp_kenr atom c_jp_kea*v_jp_isnr\n"
                     "compute         jp_nnr all reduce sum v_jp_isnr\n"
                     "compute         jp_kenrsum all reduce sum v_jp_kenr\n"
                     "variable        jp_kenrper equal c_jp_kenrsum/(c_jp_nnr+(c_jp_nnr==0))\n",
                     protocol.output.rattler_min_contacts);
  d += fmt::format("thermo_style    custom step time v_jp_keper v_jp_rotper c_jp_press[1] c_jp_press[2] "
                   "c_jp_press[3] c_jp_press[4] c_jp_press[5] c_jp_press[6] vol v_jp_phi lx ly lz xy xz yz\n"
                   "thermo_modify   norm no format float %.17g\nthermo          {}\n",
                   protocol.output.thermo_every);
  if (!protocol.output.snapshots.empty()) {
    std::string steps;
    for (std::int64_t k : protocol.output.snapshots) steps += fmt::format("{}{}", steps.empty() ? "" : ", ", k);
    d += fmt::format(
        "# Not exported: [output] snapshots = [{}] (frames at these steps of each compress stage; jampack run "
        "writes them to snapshots.h5). For frames in LAMMPS add, inside a stage, e.g.\n"
        "#   dump jp_snap all custom <every> snap.*.dump id type radius x y z vx vy vz\n",
        steps);
  }
  int index = 1;
  for (const StageSpec& s : protocol.stages) {
    d += fmt::format("\n# ---- {} ----\nreset_timestep  0\n", s.label);
    if (s.kind == StageKind::relax) {
      d += "fix             jp_nve all nve/sphere\n";
      if (s.gamma > 0) d += fmt::format("fix             jp_visc all viscous {}\n", s.gamma);
      if (s.ke_tol > 0)  // "until the kinetic energy vanished", as jampack's relax stage with ke_tol
        d += fmt::format("variable        jp_still{0} equal (v_jp_keper<{1})\n"
                         "fix             jp_halt all halt {2} v_jp_still{0} > 0.5 error continue\n",
                         index, s.ke_tol, s.check_every);
      d += fmt::format("run             {}\n", s.steps);
      if (s.ke_tol > 0) d += "unfix           jp_halt\n";
      if (s.gamma > 0) d += "unfix           jp_visc\n";
      d += "unfix           jp_nve\n";
      if (s.zero_velocities)
        d += "velocity        all set 0.0 0.0 0.0\nset             group all omega 0.0 0.0 0.0\n";
    } else if (s.kind == StageKind::shear) {
      // fix deform after pair_style (fix neigh/history must precede a fix that migrates atoms);
      // the barostat of normal = "pressure" moves the gradient length only, its tilts left to
      // fix deform (scalexy/xz/yz no).
      if (s.normal == ShearNormal::pressure)
        d += nph_fix(std::string(1, "xyz"[s.gradient_axis()]), s, " scalexy no scalexz no scaleyz no");
      else
        d += "fix             jp_nve all nve/sphere\n";
      d += fmt::format("fix             jp_deform all deform 1 {} erate {} remap {} flip {}\n"
                       "run             {}\n"
                       "unfix           jp_deform\n"
                       "unfix           {}\n",
                       name_of(s.plane), s.rate, s.remap == ShearRemap::x ? "x" : "v", s.flip ? "yes" : "no",
                       s.steps, s.normal == ShearNormal::pressure ? "jp_baro" : "jp_nve");
    } else {
      if (s.barostat == Barostat::nose_hoover) {
        d += nph_fix(name_of(s.couple), s);
      } else {
        d += "fix             jp_nve all nve/sphere\n";
        d += fmt::format("fix             jp_baro all press/berendsen {} {} {} {} modulus {}\n",
                         name_of(s.couple), s.pressure, s.pressure, s.pdamp, s.modulus);
      }
      // The stress deviation over the components the barostat controls (sim/kinetic.hpp).
      const std::string P = fmt::format("{}", s.pressure);
      const std::string normal =
          fmt::format("(c_jp_press[1]-{0})^2+(c_jp_press[2]-{0})^2+(c_jp_press[3]-{0})^2", P);
      const std::string deviation =
          s.couple == Couple::iso   ? fmt::format("abs((c_jp_press[1]+c_jp_press[2]+c_jp_press[3])/3-{0})/{0}", P)
          : s.couple == Couple::aniso ? fmt::format("sqrt({})/{}", normal, P)
                                      : fmt::format("sqrt({}+2*(c_jp_press[4]^2+c_jp_press[5]^2+c_jp_press[6]^2))/{}",
                                                    normal, P);
      d += fmt::format(
          "variable        jp_pdev{0} equal {1}\n"
          "variable        jp_done{0} equal {2}&&(v_jp_pdev{0}<{3})\n"
          "fix             jp_halt all halt {4} v_jp_done{0} > 0.5 error continue\n"
          "run             {5}\n"
          "unfix           jp_halt\nunfix           jp_baro\n",
          index, deviation,
          s.ke_of == KineticMeasure::all ? fmt::format("(v_jp_keper<{})", s.ke_tol)
                                          : fmt::format("(v_jp_kenrper<{})&&(c_jp_nnr>0)", s.ke_tol),
          s.p_tol, s.check_every, s.max_steps);
      if (s.barostat == Barostat::berendsen) d += "unfix           jp_nve\n";
    }
    ++index;
  }
  d += fmt::format("\nwrite_data      {}\n", o.final_data);
  return d;
}

}  // namespace jampack::io
