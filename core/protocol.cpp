#include "core/protocol.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <limits>

#include "core/case_document.hpp"
#include "core/case_table.hpp"
#include "core/errors.hpp"

namespace jampack {

const char* name_of(StageKind k) {
  return k == StageKind::relax ? "relax" : k == StageKind::compress ? "compress" : k == StageKind::shear ? "shear" : "pour";
}
const char* name_of(ShearPlane p) { return p == ShearPlane::xy ? "xy" : p == ShearPlane::xz ? "xz" : "yz"; }
const char* name_of(Barostat b) { return b == Barostat::nose_hoover ? "nose_hoover" : "berendsen"; }
const char* name_of(Couple c) {
  return c == Couple::iso ? "iso" : c == Couple::aniso ? "aniso" : "tri";
}

bool has_triclinic_stage(const Protocol& protocol) {
  return std::any_of(protocol.stages.begin(), protocol.stages.end(), [](const StageSpec& s) {
    return (s.kind == StageKind::compress && s.couple == Couple::tri) || s.kind == StageKind::shear;
  });
}

bool has_shear_stage(const Protocol& protocol) {
  return std::any_of(protocol.stages.begin(), protocol.stages.end(),
                     [](const StageSpec& s) { return s.kind == StageKind::shear; });
}

bool has_pour_stage(const Protocol& protocol) {
  return std::any_of(protocol.stages.begin(), protocol.stages.end(),
                     [](const StageSpec& s) { return s.kind == StageKind::pour; });
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr std::int64_t big = std::numeric_limits<std::int64_t>::max() / 4;

InitialSpec read_initial(const toml::table* t, const std::string& path) {
  CaseTable it(t, path, "initial");
  if (!t) it.fail("kind", "missing: the case file has no [initial] table; expected kind = "
                          "\"random\" with n and phi0, or file = \"start.data\"");
  InitialSpec s;
  if (it.has("kind") && !it.has("file") && t->get("kind")->is_string() && *t->get("kind")->value<std::string>() == "empty") {
    // A box without spheres, periodic in x and y, for a pour stage to fill.
    s.kind = InitialSpec::Kind::empty;
    it.string("kind", "", true, "\"empty\"");
    const toml::node* n = t->get("box_xy");
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a) it.fail("box_xy", "missing; expected the lateral lengths of the box, e.g. box_xy = [20.0, 20.0]");
    it.mark_read("box_xy");
    if (a->size() != 2) it.fail("box_xy", fmt::format("has {} values; expected two lengths [Lx, Ly]", a->size()));
    for (std::size_t k = 0; k < 2; ++k) {
      const auto v = (*a)[k].value<double>();
      if (!v || !(*v > 0) || !std::isfinite(*v))
        it.fail("box_xy", fmt::format("entry {} is not a length > 0", k + 1));
      s.box_xy[k] = *v;
    }
    it.no_unknown_keys();
    return s;
  }
  if (it.has("file")) {
    s.kind = InitialSpec::Kind::file;
    it.mark_read("kind");
    if (it.has("kind") && it.string("kind", "", false, "\"file\"") != "file")
      it.fail("kind", "is given with file; expected either kind = \"random\" or file = \"...\"");
    const std::string f = it.string("file", "", true, "a path to a configuration");
    const std::filesystem::path p(f);
    s.file = p.is_absolute() ? f : (std::filesystem::path(path).parent_path() / p).string();
    if (!std::filesystem::exists(s.file))
      it.fail("file", fmt::format("= \"{}\": {} does not exist (relative paths are relative to "
                                  "the case file's folder)", f, s.file));
    s.frame = it.integer("frame", -1, false, -big, big, "a frame index (negative from the end)");
  } else {
    const std::string kind = it.string("kind", "", true, "\"random\" or \"empty\" (or give file = \"...\")");
    if (kind != "random")
      it.fail("kind", fmt::format("= \"{}\"; expected \"random\" or \"empty\" (or give file = \"...\")", kind));
    s.kind = InitialSpec::Kind::random;
    s.n = it.integer("n", 0, true, 1, 10'000'000'000, "a number of spheres in [1, 1e10]");
    s.phi0 = it.number("phi0", 0, true, 1e-12, 0.6, "a packing fraction in (0, 0.6]");
  }
  it.no_unknown_keys();
  return s;
}

// The keys of a Nose-Hoover barostat (pressure and pdamp read by the caller): ptemp, pchain, ploop,
// drag, mtk.
void read_nose_hoover_keys(CaseTable& st, StageSpec& s, double dt) {
  s.ptemp = st.number("ptemp", 0, true, 1e-300, inf,
                      "a temperature > 0 (it sets the barostat mass (N+1) ptemp pdamp^2; an "
                      "athermal start has none of its own)");
  s.pchain = static_cast<int>(st.integer("pchain", 0, false, 0, 16, "a chain length in [0, 16]"));
  s.ploop = static_cast<int>(st.integer("ploop", 1, false, 1, 64, "a sub-cycle count in [1, 64]"));
  s.drag = st.number("drag", 0, false, 0, inf, "a drag factor >= 0");
  if (dt * s.drag / (s.pdamp * s.ploop) >= 1)
    st.fail("drag", fmt::format("= {}: the drag factor 1 - dt drag / (pdamp ploop) = {:.6g} is "
                                "not positive; expected drag < pdamp ploop / dt = {:.6g}",
                                s.drag, 1 - dt * s.drag / (s.pdamp * s.ploop), s.pdamp * s.ploop / dt));
  s.mtk = st.boolean("mtk", true);
}

// kind = "shear" (LAMMPS fix deform; see protocol.hpp and sim/shear.hpp).
void read_shear_stage(CaseTable& st, StageSpec& s, double dt) {
  s.kind = StageKind::shear;
  s.plane = st.choice<ShearPlane>("plane", ShearPlane::xz,
                                  {{"xy", ShearPlane::xy}, {"xz", ShearPlane::xz}, {"yz", ShearPlane::yz}});
  s.rate = st.number("rate", 0, true, -inf, inf, "a shear rate != 0 (1/time)");
  if (s.rate == 0) st.fail("rate", "= 0: the box would not deform; expected a shear rate != 0 (1/time)");
  // One step may tilt the box by at most 1e-2 of its gradient length (a strain of 1 in >= 100 steps).
  if (std::abs(s.rate) * dt > 1e-2)
    st.fail("rate", fmt::format("= {} with dt = {}: a strain of {:.3g} per step; expected |rate| <= "
                                "1e-2 / dt = {:.6g}", s.rate, dt, std::abs(s.rate) * dt, 1e-2 / dt));
  s.strain = st.number("strain", 0, true, 1e-300, 1e6, "a strain > 0 (tilt change / gradient length)");
  const double steps = std::round(s.strain / (std::abs(s.rate) * dt));
  if (!(steps >= 1) || steps > 1e15)
    st.fail("strain", fmt::format("= {} at rate {} and dt {}: {:.6g} steps; expected a strain that "
                                  "takes between 1 and 1e15 steps", s.strain, s.rate, dt, steps));
  s.steps = static_cast<std::int64_t>(steps);
  s.remap = st.choice<ShearRemap>("remap", ShearRemap::x, {{"x", ShearRemap::x}, {"v", ShearRemap::v}});
  s.flip = st.boolean("flip", true);
  s.normal = st.choice<ShearNormal>("normal", ShearNormal::volume,
                                    {{"volume", ShearNormal::volume}, {"pressure", ShearNormal::pressure}});
  if (s.normal == ShearNormal::pressure) {
    s.barostat = Barostat::nose_hoover;
    s.couple = Couple::aniso;  // one length, from its own normal stress
    s.pressure = st.number("pressure", 0, true, 1e-300, inf, "a target normal stress > 0");
    s.pdamp = st.number("pdamp", 0, true, 1e-300, inf, "a barostat time > 0 (LAMMPS: ~1000 dt)");
    if (s.pdamp < dt)
      st.fail("pdamp", fmt::format("= {} is shorter than the time step dt = {}; expected pdamp of "
                                   "order 1000 dt", s.pdamp, dt));
    read_nose_hoover_keys(st, s, dt);
  }
  s.check_every = st.integer("check_every", 1000, false, 1, big, "a number of steps >= 1");
}

// kind = "pour" (sim/pour.hpp); what the scene and the box must hold is checked by read_protocol.
void read_pour_stage(CaseTable& st, StageSpec& s) {
  s.kind = StageKind::pour;
  s.pour_n = st.integer("n", 0, true, 1, 1'000'000'000, "a number of spheres in [1, 1e9]");
  s.batch = st.integer("batch", 0, true, 1, 1'000'000'000, "a number of spheres per insertion >= 1");
  if (s.batch > s.pour_n) st.fail("batch", fmt::format("= {} is more than n = {}; expected batch <= n", s.batch, s.pour_n));
  s.drop_height = st.number("drop_height", 0, true, 1e-300, inf, "a height > 0 (length)");
  s.layer = st.number("layer", 0, false, 0, inf, "a thickness > 0 (length; default 4 diameters)");
  s.insert_every = st.integer("insert_every", 0, false, 0, big, "a number of steps >= 0 (0: when the last batch has fallen clear)");
  s.settle_ke = st.number("settle_ke", 0, true, 1e-300, inf, "a kinetic energy per particle > 0");
  s.check_every = st.integer("check_every", 1000, false, 1, big, "a number of steps >= 1");
  s.max_steps = st.integer("max_steps", 0, true, 1, big, "a number of steps >= 1");
}

StageSpec read_stage(const toml::table* t, int index, const std::string& path, double dt) {
  StageSpec s;
  const auto kind_node = t->get("kind");
  const std::string kind = kind_node && kind_node->is_string() ? *kind_node->value<std::string>() : "";
  s.label = fmt::format("stage {} ({})", index, kind.empty() ? "?" : kind);
  CaseTable st(t, path, s.label);
  st.string("kind", "", true, "\"relax\", \"compress\", \"shear\" or \"pour\"");
  if (kind == "relax") {
    s.kind = StageKind::relax;
    s.gamma = st.number("gamma", 0, true, 0, inf, "a viscous coefficient >= 0 (mass/time)");
    if (s.gamma * dt >= 1)
      st.fail("gamma", fmt::format("= {} with dt = {}: gamma dt >= 1 over-damps a step; expected "
                                   "gamma < 1/dt = {:.6g}", s.gamma, dt, 1 / dt));
    // (0 steps would relax nothing: a random start would reach the next stage with its overlaps)
    s.steps = st.integer("steps", 0, true, 1, big, "a number of steps >= 1");
    s.zero_velocities = st.boolean("zero_velocities", false);
    // "until the kinetic energy vanished": with ke_tol > 0 the stage stops once KE_trans / N <
    // ke_tol (tested every check_every steps), `steps` being then its cap.
    s.ke_tol = st.number("ke_tol", 0, false, 0, inf, "a kinetic energy per particle >= 0 (0: run all steps)");
    s.check_every = st.integer("check_every", 100, false, 1, big, "a number of steps >= 1");
  } else if (kind == "compress") {
    s.kind = StageKind::compress;
    s.barostat = st.choice<Barostat>("barostat", Barostat::nose_hoover,
                                     {{"nose_hoover", Barostat::nose_hoover},
                                      {"berendsen", Barostat::berendsen}});
    s.pressure = st.number("pressure", 0, true, 1e-300, inf, "a target pressure > 0");
    s.pdamp = st.number("pdamp", 0, true, 1e-300, inf, "a barostat time > 0 (LAMMPS: ~1000 dt)");
    if (s.barostat == Barostat::nose_hoover) {
      s.couple = st.choice<Couple>("couple", Couple::tri,
                                   {{"iso", Couple::iso}, {"aniso", Couple::aniso}, {"tri", Couple::tri}});
      read_nose_hoover_keys(st, s, dt);
    } else {
      s.couple = st.choice<Couple>("couple", Couple::iso, {{"iso", Couple::iso}, {"aniso", Couple::aniso}});
      s.modulus = st.number("modulus", 10, false, 1e-300, inf, "a bulk modulus > 0 (stress units)");
    }
    if (s.pdamp < dt)
      st.fail("pdamp", fmt::format("= {} is shorter than the time step dt = {}; expected pdamp of "
                                   "order 1000 dt", s.pdamp, dt));
    s.ke_tol = st.number("ke_tol", 0, true, 1e-300, inf, "a kinetic energy per particle > 0");
    s.p_tol = st.number("p_tol", 0, true, 1e-300, inf, "a relative stress deviation > 0");
    s.ke_of = st.choice<KineticMeasure>("ke_of", KineticMeasure::all,
                                        {{"all", KineticMeasure::all},
                                         {"non_rattlers", KineticMeasure::non_rattlers}});
    s.check_every = st.integer("check_every", 1000, false, 1, big, "a number of steps >= 1");
    s.max_steps = st.integer("max_steps", 0, true, 1, big, "a number of steps >= 1");
  } else if (kind == "shear") {
    read_shear_stage(st, s, dt);
  } else if (kind == "pour") {
    read_pour_stage(st, s);
  } else {
    st.fail("kind", fmt::format("= \"{}\"; expected \"relax\", \"compress\", \"shear\" or \"pour\"", kind));
  }
  st.no_unknown_keys();
  return s;
}

OutputSpec read_output(const toml::table* t, const std::string& path, const Scene& scene) {
  CaseTable ot(t, path, "output");
  OutputSpec o;
  o.thermo_every = ot.integer("thermo_every", 10000, false, 1, big, "a number of steps >= 1");
  if (const toml::node* n = t ? t->get("snapshots") : nullptr) {
    const toml::array* a = n->as_array();
    if (!a) ot.fail("snapshots", "is not a list; expected steps, e.g. [100000, 200000]");
    for (std::size_t k = 0; k < a->size(); ++k) {
      const auto v = (*a)[k].value_exact<std::int64_t>();
      if (!v || *v < 0 || (!o.snapshots.empty() && *v <= o.snapshots.back()))
        ot.fail("snapshots", fmt::format("entry {} is not a step >= 0 above the one before it", k + 1));
      o.snapshots.push_back(*v);
    }
  }
  ot.mark_read("snapshots");
  o.stage_end_snapshots = ot.boolean("stage_end_snapshots", false);
  o.checkpoint_every_steps =
      ot.integer("checkpoint_every_steps", 0, false, 0, big, "a number of steps >= 0 (0: none)");
  o.checkpoint_every_minutes =
      ot.number("checkpoint_every_minutes", 30, false, 0, inf, "minutes >= 0 (0: none)");
  const bool rolling = scene.interaction.rolling != Rolling::none;
  o.rattler_min_contacts = static_cast<int>(
      ot.integer("rattler_min_contacts", rolling ? 2 : 4, false, 0, 12, "a contact number in [0, 12]"));
  ot.no_unknown_keys();
  return o;
}

}  // namespace

Protocol read_protocol(const std::string& path) {
  const CaseDocument c = read_case_document(path);
  const toml::table& doc = c.doc;
  Protocol p;
  p.case_text = c.text;
  p.scene = read_scene(c);  // refuses unknown tables too
  CaseTable rt(doc["run"].as_table(), path, "run");
  p.seed = static_cast<std::uint64_t>(
      rt.integer("seed", 12345, false, 0, std::numeric_limits<std::int64_t>::max(), "an integer >= 0"));
  p.initial = read_initial(doc["initial"].as_table(), path);
  const toml::node* stages = doc.get("stage");
  if (!stages)
    throw InputError(fmt::format("{}: no [[stage]] table; expected at least one, e.g. [[stage]] "
                                 "kind = \"relax\"", path));
  const toml::array* list = stages->as_array();
  if (!list || !list->is_array_of_tables())
    throw InputError(fmt::format("{}: 'stage' must be an array of tables ([[stage]]), not [stage]", path));
  int index = 1;
  for (const toml::node& n : *list) p.stages.push_back(read_stage(n.as_table(), index++, path, p.scene.dt));
  // A pour is a bed on a floor under gravity, and walls and gravity belong to pours only (the other
  // stages make periodic packings).
  const bool pour = has_pour_stage(p);
  for (const StageSpec& s : p.stages) {
    if (pour && s.kind != StageKind::pour)
      throw InputError(fmt::format("{}: [{}]: a case with a pour stage has pour stages only (its bed lies on a "
                                   "floor under gravity); run the {} stage on the poured bed in a case of its own",
                                   path, s.label, name_of(s.kind)));
  }
  if (p.initial.kind == InitialSpec::Kind::empty && !pour)
    throw InputError(fmt::format("{}: [initial] kind = \"empty\" is followed by [{}]; an empty box is filled by "
                                 "a pour stage: expected kind = \"pour\"", path, p.stages.front().label));
  if (pour) {
    if (p.initial.kind != InitialSpec::Kind::empty)
      throw InputError(fmt::format("{}: [initial]: a pour starts from an empty box; expected kind = \"empty\" "
                                   "with box_xy = [Lx, Ly]", path));
    if (!p.scene.walls.lower || p.scene.walls.upper)
      throw InputError(fmt::format("{}: [walls]: a pour needs a floor (zlo) and no ceiling; expected [walls] "
                                   "zlo = 0.0 only", path));
    if (!(p.scene.gravity[2] < 0) || p.scene.gravity[0] != 0 || p.scene.gravity[1] != 0)
      throw InputError(fmt::format("{}: [gravity]: a pour needs gravity towards the floor; expected acceleration "
                                   "= [0.0, 0.0, -g] with g > 0", path));
    // The insertion layer: default 4 of the largest diameters; a batch must fit in it by random
    // sequential addition, which stays quick below a layer packing fraction of 0.3.
    const double d_max = p.scene.particles.diameter * (1 + p.scene.particles.polydispersity);
    for (StageSpec& s : p.stages) {
      if (s.layer == 0) s.layer = 4 * d_max;
      if (s.layer < d_max)
        throw InputError(fmt::format("{}: [{}] layer = {} is thinner than the largest diameter {}; expected "
                                     "layer >= {}", path, s.label, s.layer, d_max, d_max));
      const double capacity = std::floor(0.3 * p.initial.box_xy[0] * p.initial.box_xy[1] * s.layer /
                                         (M_PI / 6 * d_max * d_max * d_max));
      if (static_cast<double>(s.batch) > capacity)
        throw InputError(fmt::format("{}: [{}] batch = {}: at most {:.0f} spheres of diameter up to {} fit in the "
                                     "insertion layer ({} x {} x {} at packing fraction 0.3); expected batch <= "
                                     "{:.0f}, or a thicker layer", path, s.label, s.batch, capacity, d_max,
                                     p.initial.box_xy[0], p.initial.box_xy[1], s.layer, capacity));
    }
  } else if (p.scene.walls.any() || p.scene.has_gravity()) {
    throw InputError(fmt::format("{}: [walls] / [gravity]: relax, compress and shear stages make periodic "
                                 "packings (a shear stage on a box with walls is not a LAMMPS fix deform "
                                 "scene); walls and gravity belong to pour stages",
                                 path));
  }
  p.output = read_output(doc["output"].as_table(), path, p.scene);
  // A snapshot step must be one some compress or shear stage can reach (frames are taken in those
  // stages, step 0 being the state entering the stage): never silently dropped.
  std::int64_t reach = -1;
  for (const StageSpec& s : p.stages)
    if (s.kind != StageKind::relax) reach = std::max(reach, s.stage_steps());
  if (!p.output.snapshots.empty()) {
    if (reach < 0)
      throw InputError(fmt::format("{}: [output] snapshots: frames are written at steps of compress and shear "
                                   "stages, and this case has none; remove snapshots or add such a stage",
                                   path));
    if (p.output.snapshots.back() > reach)
      throw InputError(fmt::format("{}: [output] snapshots: step {} lies beyond every compress or shear stage's length "
                                   "(the largest is {}); expected steps in [0, {}]",
                                   path, p.output.snapshots.back(), reach, reach));
  }
  return p;
}

}  // namespace jampack
