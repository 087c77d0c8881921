// jampack fit (issue 19 §3): the weighted line S = A + B q recovers A and B of exact synthetic
// data to rounding, and of noisy data within its stated errors: over 400 noisy realisations the
// pulls (A_fit - A) / A_err and (B_fit - B) / B_err have mean 0 and standard deviation 1 and
// chi^2/dof averages 1 (the errors are right, not merely small). The command writes the JSON
// contract; bad input is refused naming it.
#define BOOST_TEST_MODULE fit
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "core/errors.hpp"
#include "core/sq_fit.hpp"
#include <cmath>
#include "tests/fixtures.hpp"

using namespace jampack;
using namespace jampack::testing;

namespace {

// Bins q = 0.05 k (k = 1..40) of S = A + B q, with Gaussian noise of standard deviation sigma(q)
// (noise = false: exact values, the same stated errors).
std::vector<SqBin> synthetic(double A, double B, std::mt19937_64& rng, bool noise) {
  std::normal_distribution<double> g(0, 1);
  std::vector<SqBin> bins;
  for (int k = 1; k <= 40; ++k) {
    SqBin b;
    b.q_mean = 0.05 * k;
    b.S_sem = 2e-4 * (1 + 0.05 * k);
    b.S_mean = A + B * b.q_mean + (noise ? b.S_sem * g(rng) : 0.0);
    b.n_vectors = 10 * k;
    bins.push_back(b);
  }
  return bins;
}

}  // namespace

BOOST_AUTO_TEST_CASE(exact_data_give_their_line) {
  std::mt19937_64 rng(1);
  const LinearFit f = fit_linear(synthetic(0.002, 0.05, rng, false), 0.0, 10.0, "synthetic");
  BOOST_TEST(f.A == 0.002, boost::test_tools::tolerance(1e-10));
  BOOST_TEST(f.B == 0.05, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.chi2_dof < 1e-20);
  BOOST_TEST(f.n_bins == 40u);
  BOOST_TEST(f.n_vectors == 8200);
  // A range selects bins by q_mean, inclusive.
  const LinearFit part = fit_linear(synthetic(0.002, 0.05, rng, false), 0.1, 0.5, "synthetic");
  BOOST_TEST(part.n_bins == 9u);
}

BOOST_AUTO_TEST_CASE(noisy_data_are_recovered_within_their_stated_errors) {
  std::mt19937_64 rng(7);
  const double A = 0.002, B = 0.05;
  const int trials = 400;
  double pull_A = 0, pull_A2 = 0, pull_B = 0, pull_B2 = 0, chi2 = 0;
  for (int t = 0; t < trials; ++t) {
    const LinearFit f = fit_linear(synthetic(A, B, rng, true), 0.0, 10.0, "synthetic");
    const double a = (f.A - A) / f.A_err, b = (f.B - B) / f.B_err;
    pull_A += a / trials;
    pull_A2 += a * a / trials;
    pull_B += b / trials;
    pull_B2 += b * b / trials;
    chi2 += f.chi2_dof / trials;
    BOOST_TEST(f.cov_AB < 0);  // q > 0: intercept and slope anti-correlated
  }
  BOOST_TEST_MESSAGE("pulls: A " << pull_A << " +- " << std::sqrt(pull_A2 - pull_A * pull_A) << ", B " << pull_B
                                 << " +- " << std::sqrt(pull_B2 - pull_B * pull_B) << ", <chi2/dof> " << chi2);
  // Means within 4 standard errors (1/sqrt(400) = 0.05), spreads within 0.1 of 1.
  BOOST_TEST(std::fabs(pull_A) < 0.2);
  BOOST_TEST(std::fabs(pull_B) < 0.2);
  BOOST_TEST(std::fabs(std::sqrt(pull_A2 - pull_A * pull_A) - 1) < 0.1);
  BOOST_TEST(std::fabs(std::sqrt(pull_B2 - pull_B * pull_B) - 1) < 0.1);
  BOOST_TEST(std::fabs(chi2 - 1) < 0.05);  // chi^2/38 has standard deviation 0.23 / sqrt(400)
}

BOOST_AUTO_TEST_CASE(fit_command_writes_the_json_contract_and_refuses_bad_input) {
  TempDir tmp("jampack_fit_cli");
  std::mt19937_64 rng(3);
  std::string csv = "# jampack 0.1.0\nq_mean,S_mean,S_sem,n_vectors\n";
  for (const SqBin& b : synthetic(0.002, 0.05, rng, false))
    csv += fmt::format("{:.17g},{:.17g},{:.17g},{}\n", b.q_mean, b.S_mean, b.S_sem, b.n_vectors);
  csv += "2.05,1.0,0,2\n";  // one vector: no error, left out only if in range
  write_bytes(tmp / "sq.csv", csv);
  const auto r = run_jampack("fit " + (tmp / "sq.csv") + " --q-range 0:3 -o " + (tmp / "fit.json"));
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string json = read_bytes(tmp / "fit.json");
  for (const char* key : {"\"A\": ", "\"A_err\": ", "\"B\": ", "\"B_err\": ", "\"cov_AB\": ", "\"chi2_dof\": ",
                          "\"q_min\": 0.0,", "\"q_max\": 3.0,", "\"n_bins\": 40,", "\"n_vectors\": 8200,", "\"skipped_bins\": 1,"})
    BOOST_TEST(contains(json, key), key << " in " << json);
  BOOST_TEST(std::stod(json.substr(json.find("\"A\": ") + 5)) == 0.002, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(std::stod(json.substr(json.find("\"B\": ") + 5)) == 0.05, boost::test_tools::tolerance(1e-11));
  write_bytes(tmp / "bad.csv", "q,S\n0.1,1\n");
  const std::pair<std::string, std::string> bad[] = {
      {(tmp / "sq.csv") + " --q-range 0.1:0.15", "bins with a standard error in q = [0.1, 0.15]"},
      {(tmp / "sq.csv") + " --q-range 3:1", "--q-range '3:1': expected QMIN:QMAX"},
      {(tmp / "bad.csv") + " --q-range 0:1", "line 1: expected the header q_mean,S_mean,S_sem,n_vectors"},
  };
  for (const auto& [args, message] : bad) {
    const auto e = run_jampack("fit " + args + " -o " + (tmp / "out.json"));
    BOOST_TEST(e.status != 0, args);
    BOOST_TEST(contains(e.output, message), args << ": " << e.output);
    BOOST_TEST(!fs::exists(tmp / "out.json"));
  }
}

// jampack prepeak (issue 19 §3): a Gaussian bump h exp(-(q - q0)^2 / (2 s^2)) on the line A + B q,
// in bins of 0.01 with errors 1e-4 and noise, over a linear-fit baseline and over a reference
// S(q) (the line itself, on other bins): position, height, FWHM = 2 sqrt(2 ln 2) s and excess
// h s sqrt(2 pi) recovered within 4 of their stated errors plus the bins' discretisation
// (1e-3 relative for the parabola and the half-height crossings at 11 bins per FWHM); no bump,
// or one cut by the range, is refused.
namespace {
std::vector<SqBin> bump(double A, double B, double h, double q0, double s, std::mt19937_64& rng, double noise) {
  std::normal_distribution<double> g(0, 1);
  std::vector<SqBin> bins;
  for (int k = 1; k <= 200; ++k) {
    SqBin b;
    b.q_mean = 0.01 * k;
    b.S_sem = 1e-4;
    b.S_mean = A + B * b.q_mean + h * std::exp(-(b.q_mean - q0) * (b.q_mean - q0) / (2 * s * s)) + noise * g(rng);
    b.n_vectors = 20;
    bins.push_back(b);
  }
  return bins;
}
}  // namespace

BOOST_AUTO_TEST_CASE(a_gaussian_bump_on_a_line_is_recovered) {
  std::mt19937_64 rng(11);
  const double A = 0.002, B = 0.05, h = 0.004, q0 = 0.8, s = 0.05;
  const std::vector<SqBin> data = bump(A, B, h, q0, s, rng, 1e-4);
  Baseline line;
  line.fit.A = A;
  line.fit.B = B;
  line.description = "the line";
  Baseline reference;
  reference.is_fit = false;
  for (int k = 0; k <= 30; ++k) reference.reference.push_back(SqBin{0.045 * k + 0.001, A + B * (0.045 * k + 0.001), 0.0, 10});
  for (const Baseline* base : {&line, &reference}) {
    const Prepeak p = find_prepeak(data, *base, 0.5, 1.1, "synthetic");
    BOOST_TEST_MESSAGE("q_peak " << p.q_peak << " +- " << p.q_peak_err << ", height " << p.height << " +- " << p.height_err
                                 << ", fwhm " << p.fwhm << " +- " << p.fwhm_err << ", excess " << p.excess << " +- "
                                 << p.excess_err);
    BOOST_TEST(std::fabs(p.q_peak - q0) < 4 * p.q_peak_err + 1e-3 * q0);
    BOOST_TEST(std::fabs(p.height - h) < 4 * p.height_err + 1e-2 * h);
    BOOST_TEST(std::fabs(p.fwhm - 2 * std::sqrt(2 * std::log(2.0)) * s) < 4 * p.fwhm_err + 1e-2 * s);
    BOOST_TEST(std::fabs(p.excess - h * s * std::sqrt(2 * M_PI)) < 4 * p.excess_err + 1e-3 * h * s);
    BOOST_TEST(p.q_peak_err > 0);
    BOOST_TEST(p.height_err > 0.5e-4);  // about one bin's error
    BOOST_TEST(p.height_err < 3e-4);
  }
  // No bump: refused. A bump cut by the range's edge: refused.
  std::mt19937_64 rng2(12);
  BOOST_CHECK_THROW(find_prepeak(bump(A, B, 0.0, q0, s, rng2, 0.0), line, 0.5, 1.1, "flat"), InputError);
  BOOST_CHECK_THROW(find_prepeak(data, line, 0.82, 1.1, "cut"), InputError);
  BOOST_CHECK_THROW(find_prepeak(data, reference, 0.5, 2.5, "beyond the reference"), InputError);
}

BOOST_AUTO_TEST_CASE(prepeak_command_writes_the_json_contract) {
  TempDir tmp("jampack_prepeak_cli");
  std::mt19937_64 rng(13);
  std::string csv = "q_mean,S_mean,S_sem,n_vectors\n", ref = csv;
  for (const SqBin& b : bump(0.002, 0.05, 0.004, 0.8, 0.05, rng, 0.0)) {
    csv += fmt::format("{:.17g},{:.17g},{:.17g},{}\n", b.q_mean, b.S_mean, b.S_sem, b.n_vectors);
    ref += fmt::format("{:.17g},{:.17g},{:.17g},{}\n", b.q_mean, 0.002 + 0.05 * b.q_mean, 1e-4, b.n_vectors);
  }
  write_bytes(tmp / "sq.csv", csv);
  write_bytes(tmp / "ref.csv", ref);
  const auto f = run_jampack("fit " + (tmp / "ref.csv") + " --q-range 0:2 -o " + (tmp / "fit.json"));
  BOOST_REQUIRE_MESSAGE(f.status == 0, f.output);
  for (const std::string base : {"--fit " + (tmp / "fit.json"), "--baseline " + (tmp / "ref.csv")}) {
    const auto r = run_jampack("prepeak " + (tmp / "sq.csv") + " " + base + " --q-range 0.5:1.1 -o " + (tmp / "p.json"));
    BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
    const std::string json = read_bytes(tmp / "p.json");
    for (const char* key : {"\"q_peak\": ", "\"q_peak_err\": ", "\"height\": ", "\"height_err\": ", "\"fwhm\": ",
                            "\"fwhm_err\": ", "\"excess\": ", "\"excess_err\": ", "\"q_min\": 0.5,", "\"q_max\": 1.1,",
                            "\"baseline\": "})
      BOOST_TEST(contains(json, key), key << " in " << json);
    BOOST_TEST(std::stod(json.substr(json.find("\"q_peak\": ") + 10)) == 0.8, boost::test_tools::tolerance(1e-3));
  }
  const auto e = run_jampack("prepeak " + (tmp / "sq.csv") + " --q-range 0.5:1.1 -o " + (tmp / "p2.json"));
  BOOST_TEST(e.status != 0);
  BOOST_TEST(contains(e.output, "prepeak needs one baseline"), e.output);
}
