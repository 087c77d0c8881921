#include "sim/lammps_export.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "core/errors.hpp"
#include "sim/dem_state.hpp"
#include "sim/run_checks.hpp"

namespace jampack::sim {

LammpsExport export_lammps(const Protocol& protocol, const std::string& case_file, const io::DeckOptions& options,
                           const std::string& version) {
  LammpsExport out;
  out.deck = io::lammps_deck(protocol, case_file, options, version);
  // LAMMPS's fix press/berendsen refuses a triclinic box (fix_press_berendsen.cpp), which a tri
  // stage or a tilted start makes; jampack run holds such a box's tilts fixed.
  const auto berendsen = std::find_if(protocol.stages.begin(), protocol.stages.end(), [](const StageSpec& s) {
    return s.kind == StageKind::compress && s.barostat == Barostat::berendsen;
  });
  auto refuse_triclinic = [&](const std::string& why, const std::string& remedy) {
    if (berendsen != protocol.stages.end())
      throw InputError(fmt::format("{}: [{}] barostat = \"berendsen\": LAMMPS's fix press/berendsen "
                                   "cannot run on a triclinic box, and {}; {}",
                                   case_file, berendsen->label, why, remedy));
  };
  if (has_triclinic_stage(protocol))
    refuse_triclinic("a stage with couple = \"tri\" makes the box triclinic",
                     "use barostat = \"nose_hoover\" there, or no tri stage");
  out.n = static_cast<std::size_t>(protocol.initial.n);
  const bool compress = std::any_of(protocol.stages.begin(), protocol.stages.end(),
                                    [](const StageSpec& s) { return s.kind == StageKind::compress; });
  if (options.create_atoms && protocol.initial.kind == InitialSpec::Kind::random) {
    // LAMMPS places the start: its box and spheres from [initial] n, phi0 and the diameters
    // (uniform in d (1 +- p): <d^3> = d^3 (1 + p^2)).
    const ParticleParams& pp = protocol.scene.particles;
    const double d = pp.diameter, p = pp.polydispersity;
    const double volume = static_cast<double>(out.n) * std::numbers::pi / 6 * d * d * d * (1 + p * p);
    check_list_fits(out.n, volume, 0.5 * d * (1 + p), std::cbrt(volume / protocol.initial.phi0), options.skin, compress,
                    case_file);
  }
  if (has_pour_stage(protocol)) {
    // A pour starts from an empty box: LAMMPS inserts every sphere itself (no initial.data).
    RunState state = make_initial_state(protocol, case_file, out.initial_description, out.initial_input);
    check_run_feasible(protocol, state.snapshot, state.mass, options.skin, true, 0.0, case_file);
    out.pour = true;
    for (const StageSpec& s : protocol.stages) out.poured += s.pour_n;
    return out;
  }
  if (!options.create_atoms) {
    RunState state = make_initial_state(protocol, case_file, out.initial_description, out.initial_input);
    check_run_feasible(protocol, state.snapshot, state.mass, options.skin, true, 0.0, case_file);
    if (!state.snapshot.box.is_orthogonal())
      refuse_triclinic(fmt::format("the initial state {} is tilted", out.initial_description),
                       "use barostat = \"nose_hoover\" there, or an orthogonal start");
    out.n = state.snapshot.particles.size();
    out.initial = std::move(state.snapshot);
  }
  return out;
}

}  // namespace jampack::sim
