#include "core/contact_params.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <fmt/format.h>
#include <map>
#include <numbers>
#include <type_traits>
#include <vector>

#include "core/case_document.hpp"
#include "core/case_table.hpp"
#include "core/errors.hpp"

namespace jampack {

double ParticleParams::mass() const {
  return std::numbers::pi / 6 * diameter * diameter * diameter * density;
}

Features features_of(const InteractionParams& p) {
  Features f;
  f.tangential = p.tangential != Tangential::none;
  f.tangential_history = p.tangential == Tangential::linear_history;
  f.rolling = p.rolling != Rolling::none;
  f.twisting = p.twisting != Twisting::none;
  return f;
}

double normal_gamma(const InteractionParams& p, double m_eff) {
  switch (p.damping) {
    case Damping::mass_velocity: return p.gamma_n * m_eff;
    case Damping::velocity: return p.gamma_n;
    case Damping::coeff_restitution: {
      const double l = std::log(p.restitution);
      const double zeta = -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
      return 2 * zeta * std::sqrt(p.kn * m_eff);
    }
    case Damping::viscoelastic: break;
  }
  throw InputError(
      "viscoelastic damping has no constant normal gamma (it scales with the contact radius)");
}

LinearContact linear_contact(double k, double gamma, double m_eff) {
  LinearContact c;
  c.omega_0 = std::sqrt(k / m_eff);
  c.zeta = gamma / (2 * std::sqrt(k * m_eff));
  if (!(c.zeta < 1))
    throw NumericalError(fmt::format(
        "damping ratio zeta = {:.4g} >= 1: the normal contact is overdamped and never rebounds",
        c.zeta));
  const double root = std::sqrt(1 - c.zeta * c.zeta);
  c.contact_time = std::numbers::pi / (c.omega_0 * root);
  c.restitution = std::exp(-c.zeta * std::numbers::pi / root);
  return c;
}

StabilityLimit stability_limit(const InteractionParams& p, double mass, double radius) {
  const double inertia = 0.4 * mass * radius * radius;
  std::vector<std::pair<double, std::string>> modes{{2 * p.kn / mass, "normal"}};
  if (p.tangential == Tangential::linear_history)
    modes.emplace_back(7 * p.kt / mass, "tangential");
  if (p.rolling == Rolling::sds) modes.emplace_back(1.25 * p.k_roll / mass, "rolling");
  if (p.twisting == Twisting::sds) modes.emplace_back(2 * p.k_twist / inertia, "twisting");
  const auto fastest = std::max_element(modes.begin(), modes.end());
  return {2 / std::sqrt(fastest->first), fastest->second};
}

StabilityLimit scene_stability_limit(const Scene& scene, double mass, double radius) {
  StabilityLimit lim = stability_limit(scene.interaction, mass, radius);
  if (scene.walls.any()) {
    const StabilityLimit wall = wall_stability_limit(scene.walls.law, mass, radius);
    if (wall.dt_max < lim.dt_max) lim = wall;
  }
  return lim;
}

StabilityLimit wall_stability_limit(const InteractionParams& p, double mass, double radius) {
  const double inertia = 0.4 * mass * radius * radius;
  std::vector<std::pair<double, std::string>> modes{{p.kn / mass, "wall normal"}};
  if (p.tangential == Tangential::linear_history)
    modes.emplace_back(3.5 * p.kt / mass, "wall tangential");
  if (p.rolling == Rolling::sds) modes.emplace_back(2.5 * p.k_roll / mass, "wall rolling");
  if (p.twisting == Twisting::sds) modes.emplace_back(p.k_twist / inertia, "wall twisting");
  const auto fastest = std::max_element(modes.begin(), modes.end());
  return {2 / std::sqrt(fastest->first), fastest->second};
}

namespace {

// The [interaction] keys (also the wall law's, from a table merged over [interaction]).
InteractionParams read_interaction(CaseTable& it) {
  constexpr double inf = INFINITY;
  InteractionParams p;
  p.kn = it.number("kn", 1.0, true, 1e-300, inf, "a positive stiffness (force/length)");
  p.damping = it.choice<Damping>("damping", Damping::mass_velocity,
                                 {{"mass_velocity", Damping::mass_velocity},
                                  {"velocity", Damping::velocity},
                                  {"viscoelastic", Damping::viscoelastic},
                                  {"coeff_restitution", Damping::coeff_restitution}});
  if (p.damping == Damping::coeff_restitution)
    p.restitution = it.number("restitution", 0, true, 1e-12, 1.0,
                              "a coefficient of restitution in (0, 1]");
  else
    p.gamma_n = it.number("gamma_n", 0.0, false, 0.0, inf, "a damping coefficient >= 0");
  p.limit_damping = it.boolean("limit_damping", false);
  p.tangential = it.choice<Tangential>("tangential", Tangential::none,
                                       {{"none", Tangential::none},
                                        {"linear_history", Tangential::linear_history},
                                        {"linear_nohistory", Tangential::linear_nohistory}});
  const bool tang = p.tangential != Tangential::none;
  if (p.tangential == Tangential::linear_history)
    p.kt = it.number("kt", 0, true, 0.0, inf, "a tangential stiffness >= 0");
  if (tang) {
    p.xgamma_t = it.number("xgamma_t", 0, false, 0.0, inf, "a ratio >= 0");
    p.mu_s = it.number("mu_s", 0, true, 0.0, inf, "a sliding friction coefficient >= 0");
  }
  p.rolling = it.choice<Rolling>("rolling", Rolling::none,
                                 {{"none", Rolling::none}, {"sds", Rolling::sds}});
  if (p.rolling == Rolling::sds) {
    p.k_roll = it.number("k_roll", 0, true, 0.0, inf, "a rolling stiffness >= 0");
    p.gamma_roll = it.number("gamma_roll", 0, false, 0.0, inf, "a damping coefficient >= 0");
    p.mu_roll = it.number("mu_roll", 0, true, 0.0, inf, "a rolling friction coefficient >= 0");
  }
  p.twisting = it.choice<Twisting>(
      "twisting", Twisting::none,
      {{"none", Twisting::none}, {"sds", Twisting::sds}, {"marshall", Twisting::marshall}});
  if (p.twisting == Twisting::sds) {
    p.k_twist = it.number("k_twist", 0, true, 0.0, inf, "a twisting stiffness >= 0");
    p.gamma_twist = it.number("gamma_twist", 0, false, 0.0, inf, "a damping coefficient >= 0");
    p.mu_twist = it.number("mu_twist", 0, true, 0.0, inf, "a twisting friction coefficient >= 0");
  }
  if (p.twisting == Twisting::marshall && p.tangential != Tangential::linear_history)
    it.fail("twisting", "= \"marshall\" derives from the tangential spring; expected tangential = "
                        "\"linear_history\"");
  return p;
}

}  // namespace

CaseDocument read_case_document(const std::string& path) {
  CaseDocument c;
  c.path = path;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot be read; expected a TOML case file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  c.text = ss.str();
  try {
    c.doc = toml::parse(c.text, path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: {}", path, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  return c;
}

Scene read_scene(const std::string& path) { return read_scene(read_case_document(path)); }

Scene read_scene(const CaseDocument& c) {
  const std::string& path = c.path;
  const toml::table& doc = c.doc;
  for (const auto& [k, v] : doc)
    if (k != "interaction" && k != "particles" && k != "run" && k != "walls" && k != "gravity" &&
        k != "initial" && k != "stage" && k != "output")
      throw InputError(fmt::format("{}: unknown table [{}]; expected [interaction], [particles], "
                                   "[run], [walls], [gravity], or for `jampack run` [initial], "
                                   "[[stage]], [output]",
                                   path, k.str()));
  Scene s;
  constexpr double inf = INFINITY;
  CaseTable it(doc["interaction"].as_table(), path, "interaction");
  s.interaction = read_interaction(it);
  it.no_unknown_keys();

  CaseTable pt(doc["particles"].as_table(), path, "particles");
  s.particles.diameter = pt.number("diameter", 1.0, false, 1e-300, inf, "a positive length");
  s.particles.density =
      pt.number("density", s.particles.density, false, 1e-300, inf, "a positive mass density");
  s.particles.polydispersity = pt.number("polydispersity", 0.0, false, 0.0, 0.9,
                                         "a fraction p in [0, 0.9]: diameters uniform in [d(1-p), d(1+p)]");
  pt.no_unknown_keys();

  if (const toml::table* wt = doc["walls"].as_table()) {
    // The wall law: [interaction] with the [walls] keys (other than zlo, zhi) laid over it.
    toml::table merged = doc["interaction"].as_table() ? *doc["interaction"].as_table() : toml::table{};
    for (const auto& [k, v] : *wt)
      if (k != "zlo" && k != "zhi") merged.insert_or_assign(k, v);
    CaseTable wl(&merged, path, "walls");
    s.walls.law = read_interaction(wl);
    wl.no_unknown_keys_in(wt, {"zlo", "zhi"});
    CaseTable wz(wt, path, "walls");
    s.walls.lower = wt->contains("zlo");
    s.walls.upper = wt->contains("zhi");
    if (s.walls.lower) s.walls.z_lower = wz.number("zlo", 0, true, -inf, inf, "the z of a floor");
    if (s.walls.upper) s.walls.z_upper = wz.number("zhi", 0, true, -inf, inf, "the z of a ceiling");
    if (!s.walls.any())
      wz.fail("zlo", "missing; expected zlo and/or zhi (the z of a floor and/or a ceiling)");
    if (s.walls.lower && s.walls.upper && !(s.walls.z_upper > s.walls.z_lower))
      wz.fail("zhi", fmt::format("= {} is not above zlo = {}", s.walls.z_upper, s.walls.z_lower));
  }
  if (const toml::table* gt = doc["gravity"].as_table()) {
    CaseTable gg(gt, path, "gravity");
    const toml::array* g = gt->get_as<toml::array>("acceleration");
    if (!g || g->size() != 3)
      gg.fail("acceleration", "missing or not a list; expected [gx, gy, gz] in length/time^2");
    for (int c = 0; c < 3; ++c) {
      const auto v = (*g)[c].value<double>();
      if (!v || !std::isfinite(*v))
        gg.fail("acceleration", fmt::format("component {} is not a finite number", c));
      s.gravity[c] = *v;
    }
    gg.mark_read("acceleration");
    gg.no_unknown_keys();
  }

  CaseTable rt(doc["run"].as_table(), path, "run");
  s.dt = rt.number("dt", 0, true, 1e-300, inf, "a positive time step");
  rt.mark_read("seed");  // the random start's seed: read_protocol (core/protocol.hpp)
  rt.no_unknown_keys();
  // The smallest sphere a polydisperse random start can make has the highest frequencies.
  ParticleParams smallest = s.particles;
  smallest.diameter *= 1 - s.particles.polydispersity;
  const StabilityLimit lim = scene_stability_limit(s, smallest.mass(), 0.5 * smallest.diameter);
  if (s.dt > lim.dt_max)
    rt.fail("dt", fmt::format("= {} exceeds the velocity-Verlet stability limit {:.6g} of the {} "
                              "mode (2/omega); expected dt well below it",
                              s.dt, lim.dt_max, lim.mode));
  return s;
}

}  // namespace jampack

namespace jampack {
namespace {

std::string describe_interaction(const InteractionParams& p, const std::string& table) {
  constexpr const char* damping[] = {"mass_velocity", "velocity", "viscoelastic", "coeff_restitution"};
  constexpr const char* tangential[] = {"none", "linear_history", "linear_nohistory"};
  constexpr const char* rolling[] = {"none", "sds"};
  constexpr const char* twisting[] = {"none", "sds", "marshall"};
  std::string s;
  const auto line = [&](const char* key, const auto& value) {
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(value)>>)
      s += fmt::format("[{}] {} = {:.17g}\n", table, key, value);
    else
      s += fmt::format("[{}] {} = {}\n", table, key, value);
  };
  line("kn", p.kn);
  line("damping", damping[static_cast<int>(p.damping)]);
  line("gamma_n", p.gamma_n);
  line("restitution", p.restitution);
  line("limit_damping", p.limit_damping);
  line("tangential", tangential[static_cast<int>(p.tangential)]);
  line("kt", p.kt);
  line("xgamma_t", p.xgamma_t);
  line("mu_s", p.mu_s);
  line("rolling", rolling[static_cast<int>(p.rolling)]);
  line("k_roll", p.k_roll);
  line("gamma_roll", p.gamma_roll);
  line("mu_roll", p.mu_roll);
  line("twisting", twisting[static_cast<int>(p.twisting)]);
  line("k_twist", p.k_twist);
  line("gamma_twist", p.gamma_twist);
  line("mu_twist", p.mu_twist);
  return s;
}

}  // namespace

std::string describe_scene(const Scene& scene) {
  std::string s = describe_interaction(scene.interaction, "interaction");
  s += fmt::format("[particles] diameter = {:.17g}\n[particles] density = {:.17g}\n[run] dt = {:.17g}\n",
                   scene.particles.diameter, scene.particles.density, scene.dt);
  if (scene.walls.lower) s += fmt::format("[walls] zlo = {:.17g}\n", scene.walls.z_lower);
  if (scene.walls.upper) s += fmt::format("[walls] zhi = {:.17g}\n", scene.walls.z_upper);
  if (scene.walls.any()) s += describe_interaction(scene.walls.law, "walls");
  if (scene.has_gravity())
    s += fmt::format("[gravity] acceleration = [{:.17g}, {:.17g}, {:.17g}]\n", scene.gravity[0],
                     scene.gravity[1], scene.gravity[2]);
  return s;
}

}  // namespace jampack
