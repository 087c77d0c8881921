// Contact-law parameters: closed forms against analytic values and LAMMPS measurements
// (dem-model.md §1.2, §4.1), the stability limit, and case-file validation.
#define BOOST_TEST_MODULE contact_params
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>

#include "core/contact_params.hpp"
#include "core/errors.hpp"
#include "core/protocol.hpp"

using namespace jampack;
namespace fs = std::filesystem;

namespace {
std::string message_of(const std::string& toml_text) {
  const fs::path p = fs::temp_directory_path() / ("jampack_case_" + std::to_string(getpid()) + ".toml");
  { std::ofstream(p) << toml_text; }
  try {
    read_scene(p.string());
  } catch (const InputError& e) {
    fs::remove(p);
    return e.what();
  }
  fs::remove(p);
  return "no error";
}
const std::string good_interaction = "[interaction]\nkn = 1.0\ndamping = \"mass_velocity\"\ngamma_n = 0.5\n";
}  // namespace

BOOST_AUTO_TEST_SUITE(contact_params)

BOOST_AUTO_TEST_CASE(restitution_matches_closed_form_and_lammps_measurement) {
  // Two unit-mass spheres (m_eff = 1/2), k = 1, eta = 0.5. LAMMPS measured e = 0.56895
  // (mass_velocity) and 0.30500 (velocity) at dt = 1e-3; the closed forms give 0.56879, 0.30501.
  InteractionParams p;
  p.gamma_n = 0.5;
  p.damping = Damping::mass_velocity;
  const auto mv = linear_contact(p.kn, normal_gamma(p, 0.5), 0.5);
  BOOST_TEST(std::abs(mv.restitution - 0.56879) < 1e-5);
  BOOST_TEST(std::abs(mv.restitution - 0.56895) < 3e-4);
  p.damping = Damping::velocity;
  const auto v = linear_contact(p.kn, normal_gamma(p, 0.5), 0.5);
  BOOST_TEST(std::abs(v.restitution - 0.30501) < 1e-5);
  // Undamped: t_c = pi sqrt(m_eff / k), e = 1.
  const auto u = linear_contact(1.0, 0.0, 0.5);
  BOOST_TEST(u.contact_time == std::numbers::pi * std::sqrt(0.5), boost::test_tools::tolerance(1e-15));
  BOOST_TEST(u.restitution == 1.0);
}

BOOST_AUTO_TEST_CASE(coeff_restitution_mapping_inverts_exactly) {
  InteractionParams p;
  p.damping = Damping::coeff_restitution;
  for (double e : {0.05, 0.3, 0.57, 0.9, 0.999}) {
    p.restitution = e;
    for (double m_eff : {0.5, 1.0, 3.7}) {
      const auto c = linear_contact(p.kn, normal_gamma(p, m_eff), m_eff);
      BOOST_TEST(c.restitution == e, boost::test_tools::tolerance(1e-13));
    }
  }
}

BOOST_AUTO_TEST_CASE(overdamped_contact_is_refused) {
  BOOST_CHECK_THROW(linear_contact(1.0, 2.0, 1.0), NumericalError);  // zeta = 1
  InteractionParams p;
  p.damping = Damping::viscoelastic;
  BOOST_CHECK_THROW(normal_gamma(p, 0.5), InputError);
}

BOOST_AUTO_TEST_CASE(stability_limit_takes_the_fastest_mode) {
  InteractionParams p;  // normal only: omega^2 = 2 k / m
  BOOST_TEST(stability_limit(p, 1.0, 0.5).dt_max == 2 / std::sqrt(2.0),
             boost::test_tools::tolerance(1e-15));
  BOOST_TEST(stability_limit(p, 1.0, 0.5).mode == "normal");
  p.tangential = Tangential::linear_history;
  p.kt = 0.5;  // 7 kt / m = 3.5 > 2
  BOOST_TEST(stability_limit(p, 1.0, 0.5).mode == "tangential");
  BOOST_TEST(stability_limit(p, 1.0, 0.5).dt_max == 2 / std::sqrt(3.5),
             boost::test_tools::tolerance(1e-15));
  p.twisting = Twisting::sds;
  p.k_twist = 0.1;  // 2 k / I = 0.2 / 0.1 = 2 < 3.5
  BOOST_TEST(stability_limit(p, 1.0, 0.5).mode == "tangential");
  p.k_twist = 1.0;  // 20 > 3.5
  BOOST_TEST(stability_limit(p, 1.0, 0.5).mode == "twisting");
  BOOST_TEST(stability_limit(p, 1.0, 0.5).dt_max == 2 / std::sqrt(20.0),
             boost::test_tools::tolerance(1e-14));
}

BOOST_AUTO_TEST_CASE(paper_case_files_load_with_their_feature_sets) {
  const std::string dir = std::string(JAMPACK_SOURCE_DIR) + "/cases/";
  const Scene s = read_scene(dir + "jam_mus0.3.toml");
  BOOST_TEST(s.interaction.mu_s == 0.3);
  BOOST_TEST(s.dt == 0.03);
  BOOST_TEST(s.particles.mass() == 1.0, boost::test_tools::tolerance(1e-14));
  const Features f = features_of(s.interaction);
  BOOST_TEST(f.tangential);
  BOOST_TEST(f.tangential_history);
  BOOST_TEST(!f.rolling);
  BOOST_TEST(!f.twisting);
  const Scene a = read_scene(dir + "jam_all0.3.toml");
  BOOST_TEST(features_of(a.interaction).rolling);
  BOOST_TEST(features_of(a.interaction).twisting);
  BOOST_TEST(a.interaction.mu_twist == 0.075);
  BOOST_TEST((features_of(InteractionParams{}) == Features{}));  // frictionless: nothing enabled
}

BOOST_AUTO_TEST_CASE(bad_case_files_name_file_table_key_and_expectation) {
  BOOST_TEST(message_of(good_interaction + "[run]\ndt = 0.03\n") == "no error");
  std::string m = message_of(good_interaction + "mu = 0.3\n[run]\ndt = 0.03\n");
  BOOST_TEST(m.find("[interaction] mu is not a known key") != std::string::npos);
  BOOST_TEST(m.find(".toml") != std::string::npos);
  m = message_of("[interaction]\ndamping = \"mass_velocity\"\n[run]\ndt = 0.03\n");
  BOOST_TEST(m.find("kn missing") != std::string::npos);
  m = message_of("[interaction]\nkn = 1\ndamping = \"hertz\"\n[run]\ndt = 0.03\n");
  BOOST_TEST(m.find("\"coeff_restitution\"") != std::string::npos);
  m = message_of("[interaction]\nkn = -1\n[run]\ndt = 0.03\n");
  BOOST_TEST(m.find("kn = -1 is out of range") != std::string::npos);
  m = message_of(good_interaction + "[run]\ndt = 1.5\n");
  BOOST_TEST(m.find("stability limit 1.41421") != std::string::npos);
  BOOST_TEST(m.find("normal mode") != std::string::npos);
  m = message_of(good_interaction + "[run]\ndt = nan\n");
  BOOST_TEST(m.find("[run] dt") != std::string::npos);
  m = message_of("[interaction\nkn = 1\n");
  BOOST_TEST(m.find(":1:") != std::string::npos);  // TOML syntax error with its line
  m = message_of(good_interaction + "tangential = \"linear_history\"\nkt = 0.2\n[run]\ndt = 0.03\n");
  BOOST_TEST(m.find("mu_s missing") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(walls_and_gravity_load_with_the_wall_law_defaulting_to_the_pair_law) {
  const Scene p = read_scene(std::string(JAMPACK_SOURCE_DIR) + "/cases/pour_mus0.3_floor.toml");
  BOOST_TEST(p.walls.lower);
  BOOST_TEST(!p.walls.upper);
  BOOST_TEST(p.walls.z_lower == 0.0);
  BOOST_TEST(p.gravity[2] == -1e-7);
  BOOST_TEST(p.has_gravity());
  // The floor is frictionless; the rest of its law is [interaction]'s.
  BOOST_TEST((p.walls.law.tangential == Tangential::none));
  BOOST_TEST((p.interaction.tangential == Tangential::linear_history));
  BOOST_TEST(p.walls.law.kn == p.interaction.kn);
  BOOST_TEST(p.walls.law.gamma_n == 0.3);
  const Scene j = read_scene(std::string(JAMPACK_SOURCE_DIR) + "/cases/jam_mus0.3.toml");
  BOOST_TEST(!j.walls.any());
  BOOST_TEST(!j.has_gravity());
  // A ceiling with its own stiffness and friction.
  const std::string base = good_interaction + "tangential = \"linear_history\"\nkt = 0.2\nmu_s = 0.3\n[run]\ndt = 0.03\n";
  BOOST_TEST(message_of(base + "[walls]\nzlo = -1\nzhi = 9\nkn = 2.0\nmu_s = 0.5\n") == "no error");
  BOOST_TEST(message_of(base + "[walls]\nzlo = 1\nzhi = 1\n").find("[walls] zhi = 1 is not above zlo = 1") !=
             std::string::npos);
  BOOST_TEST(message_of(base + "[walls]\nkn = 2\n").find("zlo missing") != std::string::npos);
  BOOST_TEST(message_of(base + "[walls]\nzlo = 0\nmus = 0.5\n").find("[walls] mus is not a known key") !=
             std::string::npos);
  BOOST_TEST(message_of(base + "[walls]\nzlo = 0\ndamping = \"tsuji\"\n").find("[walls] damping") !=
             std::string::npos);
  BOOST_TEST(message_of(base + "[gravity]\nacceleration = [0, 0]\n").find("[gravity] acceleration") !=
             std::string::npos);
  BOOST_TEST(message_of(base + "[gravity]\nacceleration = [0, 0, nan]\n").find("component 2") !=
             std::string::npos);
  BOOST_TEST(message_of(base + "[gravity]\ng = [0, 0, -1]\n").find("[gravity] acceleration missing") !=
             std::string::npos);
  BOOST_TEST(message_of(base + "[wall]\nzlo = 0\n").find("unknown table [wall]") != std::string::npos);
  // The wall modes are stiffer for rolling (5 k_roll / 2m against 5 k_roll / 4m between spheres):
  // a dt stable between spheres can be unstable against the wall.
  InteractionParams r;
  r.rolling = Rolling::sds;
  r.k_roll = 10.0;
  BOOST_TEST(stability_limit(r, 1.0, 0.5).dt_max == 2 / std::sqrt(12.5), boost::test_tools::tolerance(1e-14));
  BOOST_TEST(wall_stability_limit(r, 1.0, 0.5).dt_max == 2 / std::sqrt(25.0), boost::test_tools::tolerance(1e-14));
  BOOST_TEST(wall_stability_limit(r, 1.0, 0.5).mode == "wall rolling");
  const std::string roll = good_interaction + "rolling = \"sds\"\nk_roll = 10.0\nmu_roll = 0.1\n[run]\ndt = 0.5\n";
  BOOST_TEST(message_of(roll) == "no error");
  const std::string m = message_of(roll + "[walls]\nzlo = 0\n");
  BOOST_TEST(m.find("stability limit 0.4 of the wall rolling mode") != std::string::npos);
}

// The shipped protocol cases (cases/paper at full size, cases/small at N = 1000 / 4000,
// cases/timeline the N = 1e5 time sequences of Fig. 4, written by tools/make_cases.py) all load,
// and each holds what its name says: N, the frictions, the barostat and the pressures; every one
// shares the documented defaults (gamma_n 0.3, Pdamp 12, ptemp 0.08 x P / 1e-5, drag 0, ke_tol
// 1e-12) unless its variant changes one, and the step cap is the paper's 1e8 or the small cases'
// 2e6 (3e7 for P = 1e-7; the time sequences stop at 2e5 / 4e5 steps and keep snapshots along the
// way). Names: jam_<mus|all><mu>[_variant]_N<n>.toml.
BOOST_AUTO_TEST_CASE(every_shipped_case_file_loads_and_holds_what_its_name_says) {
  const std::regex name_rule(R"(jam_(mus|all)([0-9.]+)(_[A-Za-z0-9_.-]+)?_N([0-9e.]+)\.toml)");
  int checked = 0;
  for (const char* folder : {"cases/paper", "cases/small", "cases/timeline", "cases/iro"}) {
    for (const auto& entry : fs::directory_iterator(fs::path(JAMPACK_SOURCE_DIR) / folder)) {
      const std::string file = entry.path().filename().string();
      std::smatch m;
      BOOST_TEST_CONTEXT(folder << "/" << file) {
        BOOST_REQUIRE(std::regex_match(file, m, name_rule));
        const Protocol p = read_protocol(entry.path().string());
        const double mu = std::stod(m[2].str());
        const std::string variant = m[3].str();
        const bool stiff = variant == "_P1e-7";  // P = 1e-7: ke_tol scaled down with P^2
        BOOST_TEST((p.initial.kind == InitialSpec::Kind::random));
        BOOST_TEST(static_cast<double>(p.initial.n) == std::stod(m[4].str()));
        BOOST_TEST(p.scene.interaction.mu_s == mu);
        BOOST_TEST(p.scene.interaction.gamma_n == 0.3);
        const bool all = m[1].str() == "all";
        BOOST_TEST(p.scene.interaction.mu_roll == (all ? mu : 0.0));
        BOOST_TEST(p.scene.interaction.mu_twist == (all ? mu * 0.25 : 0.0));  // mu_t R_eff
        BOOST_TEST(p.initial.phi0 == (variant.rfind("_phi0_", 0) == 0 ? std::stod(variant.substr(6)) : 0.01));
        BOOST_REQUIRE(p.stages.size() >= 2u);
        BOOST_TEST((p.stages[0].kind == StageKind::relax));
        // _shear: the jam's stages, then a shear stage (its keys: tests/test_shear.cpp)
        const bool sheared = variant == "_shear";
        if (sheared) BOOST_TEST((p.stages.back().kind == StageKind::shear));
        std::vector<double> pressures;
        for (std::size_t k = 1; k < p.stages.size() - (sheared ? 1 : 0); ++k) {
          const StageSpec& s = p.stages[k];
          BOOST_TEST((s.kind == StageKind::compress));
          pressures.push_back(s.pressure);
          const bool berendsen = variant == "_berendsen";
          BOOST_TEST((s.barostat == (berendsen ? Barostat::berendsen : Barostat::nose_hoover)));
          BOOST_TEST(s.pdamp == (berendsen ? 30.0 : 12.0));
          if (!berendsen) {
            BOOST_TEST((s.couple == Couple::tri));
            BOOST_TEST(s.drag == (variant == "_drag2" ? 2.0 : 0.0));
            // ptemp scales with the stage's pressure (0.08 at 1e-5): the same drive of the dilute gas;
            // but P x 10 keeps the default barostat ("maintaining our original packing strategy")
            const double ptemp = variant == "_P10x" ? 0.08 : 0.08 * s.pressure / 1e-5;
            BOOST_TEST(s.ptemp == ptemp, boost::test_tools::tolerance(1e-12));
          }
          BOOST_TEST(s.ke_tol == (stiff ? 1e-18 : 1e-12));
          BOOST_TEST((s.ke_of == (stiff ? KineticMeasure::non_rattlers : KineticMeasure::all)));
          const bool timeline = variant == "_timeline";
          const bool full = std::string(folder) == "cases/paper" || std::string(folder) == "cases/iro";
          BOOST_TEST(s.max_steps == (full ? 100000000
                                     : stiff                           ? 30000000
                                     : timeline                        ? (mu > 0 ? 200000 : 400000)
                                                                       : 2000000));
        }
        const std::vector<double> expected = variant == "_overcompress" ? std::vector<double>{1e-3, 1e-5}
                                             : variant == "_P10x"       ? std::vector<double>{1e-4}
                                             : variant == "_P100x"      ? std::vector<double>{1e-3}
                                             : stiff                     ? std::vector<double>{1e-7}
                                                                        : std::vector<double>{1e-5};
        BOOST_TEST(pressures == expected, boost::test_tools::tolerance(1e-12) << boost::test_tools::per_element());
        if (variant == "_timeline") {
          std::vector<std::int64_t> frames = {50000, 100000, 200000};
          if (mu == 0) frames.push_back(400000);
          BOOST_TEST(p.output.snapshots == frames, boost::test_tools::per_element());
          BOOST_TEST(p.initial.n == 100000u);
        }
        ++checked;
      }
    }
  }
  // The paper's 24 isotropic cases (mu_s = 0, 0.03, 0.1, 0.2, 0.3, 1.0 at 1e6 and 1e7, ...); 23 small
  // variants (all three frictions at N = 1e7 and 8e7 share jam_all0.3_N4000), the P = 1e-7 case and
  // the two time sequences; the three N = 3e5 packings of cases/iro; the sheared all-friction
  // packing (jam_all0.3_shear_N1e7) and its small variant.
  BOOST_TEST(checked == 24 + 23 + 1 + 2 + 3 + 2);
}

BOOST_AUTO_TEST_SUITE_END()
