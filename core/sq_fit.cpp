#include "core/sq_fit.hpp"

#include <fmt/format.h>
#include <gsl/gsl_fit.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <algorithm>

#include "core/errors.hpp"
#include "core/io/text_reader.hpp"

namespace jampack {

std::vector<SqBin> read_binned_sq(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open for reading", path));
  std::vector<SqBin> bins;
  bool header = false;
  long line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF line ends (a CSV saved on Windows)
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "q_mean,S_mean,S_sem,n_vectors")
        throw InputError(fmt::format("{}: line {}: expected the header q_mean,S_mean,S_sem,n_vectors of a binned S(q) "
                                     "(jampack sq -o), found '{}'", path, line_no, line.substr(0, 80)));
      header = true;
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream fields(line);
    for (std::string c; std::getline(fields, c, ',');) cells.push_back(c);
    if (cells.size() != 4)
      throw InputError(fmt::format("{}: line {}: expected 4 columns, found {}", path, line_no, cells.size()));
    SqBin b;
    double v[4];
    const char* names[] = {"q_mean", "S_mean", "S_sem", "n_vectors"};
    for (int k = 0; k < 4; ++k)
      if (!io::parse_double(cells[k], v[k]) || !std::isfinite(v[k]))
        throw InputError(fmt::format("{}: line {}: {} '{}' is not a finite number", path, line_no, names[k], cells[k]));
    if (!(v[0] > 0) || !(v[2] >= 0) || !(v[3] >= 1) || v[3] != std::floor(v[3]))
      throw InputError(fmt::format("{}: line {}: expected q_mean > 0, S_sem >= 0 and a whole n_vectors >= 1", path, line_no));
    b.q_mean = v[0];
    b.S_mean = v[1];
    b.S_sem = v[2];
    b.n_vectors = static_cast<long>(v[3]);
    bins.push_back(b);
  }
  if (!header) throw InputError(fmt::format("{}: no header q_mean,S_mean,S_sem,n_vectors: not a binned S(q)", path));
  return bins;
}

LinearFit fit_linear(const std::vector<SqBin>& bins, double q_min, double q_max, const std::string& where) {
  std::vector<double> q, S, w;
  LinearFit f;
  f.q_min = q_min;
  f.q_max = q_max;
  for (const SqBin& b : bins) {
    if (b.q_mean < q_min || b.q_mean > q_max) continue;
    if (!(b.S_sem > 0)) {
      ++f.skipped;
      continue;
    }
    q.push_back(b.q_mean);
    S.push_back(b.S_mean);
    w.push_back(1 / (b.S_sem * b.S_sem));
    f.n_vectors += b.n_vectors;
  }
  f.n_bins = q.size();
  if (f.n_bins < 3)
    throw InputError(fmt::format("{}: {} bins with a standard error in q = [{}, {}] ({} of one vector left out); a "
                                 "line needs at least 3: widen --q-range",
                                 where, f.n_bins, q_min, q_max, f.skipped));
  double cov00 = 0, cov01 = 0, cov11 = 0, chi2 = 0;
  gsl_fit_wlinear(q.data(), 1, w.data(), 1, S.data(), 1, q.size(), &f.A, &f.B, &cov00, &cov01, &cov11, &chi2);
  f.A_err = std::sqrt(cov00);
  f.B_err = std::sqrt(cov11);
  f.cov_AB = cov01;
  f.chi2_dof = chi2 / static_cast<double>(f.n_bins - 2);
  return f;
}

namespace {
// The provenance keys every JSON output of jampack ends with.
void add_provenance(nlohmann::ordered_json& j, const Provenance& p) {
  j["program"] = p.program;
  j["version"] = p.version;
  j["command_line"] = p.command_line;
  j["input"] = p.input_path;
  j["input_checksum"] = p.input_checksum;
}
}  // namespace

// Numbers are written as the shortest decimal that reads back the same double (nlohmann::json).
std::string fit_json(const LinearFit& f, const Provenance& p) {
  nlohmann::ordered_json j;
  j["A"] = f.A;
  j["A_err"] = f.A_err;
  j["B"] = f.B;
  j["B_err"] = f.B_err;
  j["cov_AB"] = f.cov_AB;
  j["chi2_dof"] = f.chi2_dof;
  j["q_min"] = f.q_min;
  j["q_max"] = f.q_max;
  j["n_bins"] = f.n_bins;
  j["n_vectors"] = f.n_vectors;
  j["skipped_bins"] = f.skipped;
  j["model"] = "S = A + B q, weights 1 / S_sem^2 (gsl_fit_wlinear)";
  add_provenance(j, p);
  return j.dump(2) + "\n";
}

namespace {

// The peak measures of one excess curve E(q_k); false if a measure is undefined (the largest
// excess on an edge, or a half height not crossed on both sides).
struct PeakMeasures {
  double q_peak, height, fwhm, excess;
};
bool measure(const std::vector<double>& q, const std::vector<double>& E, PeakMeasures& m) {
  const std::size_t n = q.size();
  const std::size_t k = static_cast<std::size_t>(std::max_element(E.begin(), E.end()) - E.begin());
  if (k == 0 || k + 1 == n) return false;
  // Parabola through (q_{k-1}, E_{k-1}), (q_k, E_k), (q_{k+1}, E_{k+1}): its vertex.
  const double x0 = q[k - 1], x1 = q[k], x2 = q[k + 1], y0 = E[k - 1], y1 = E[k], y2 = E[k + 1];
  const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1), a = (d12 - d01) / (x2 - x0);
  if (!(a < 0)) return false;
  const double b = d01 - a * (x0 + x1);  // E = a x^2 + b x + c near the peak
  m.q_peak = -b / (2 * a);
  m.height = y1 + (m.q_peak - x1) * (b + a * (m.q_peak + x1));
  if (!(m.height > 0)) return false;
  const double half = 0.5 * m.height;
  std::size_t l = k, r = k;
  while (l > 0 && E[l] > half) --l;
  while (r + 1 < n && E[r] > half) ++r;
  if (E[l] > half || E[r] > half) return false;
  const double q_left = q[l] + (half - E[l]) * (q[l + 1] - q[l]) / (E[l + 1] - E[l]);
  const double q_right = q[r - 1] + (half - E[r - 1]) * (q[r] - q[r - 1]) / (E[r] - E[r - 1]);
  m.fwhm = q_right - q_left;
  m.excess = 0;
  for (std::size_t j = 0; j + 1 < n; ++j) m.excess += 0.5 * (E[j] + E[j + 1]) * (q[j + 1] - q[j]);
  return true;
}

// The baseline at q and its standard error.
void baseline_at(const Baseline& b, double q, const std::string& where, double& value, double& error) {
  if (b.is_fit) {
    value = b.fit.A + b.fit.B * q;
    error = std::sqrt(std::max(0.0, b.fit.A_err * b.fit.A_err + q * q * b.fit.B_err * b.fit.B_err + 2 * q * b.fit.cov_AB));
    return;
  }
  const auto& r = b.reference;
  const auto hi = std::lower_bound(r.begin(), r.end(), q, [](const SqBin& x, double v) { return x.q_mean < v; });
  if (hi == r.end() || (hi == r.begin() && hi->q_mean != q))
    throw InputError(fmt::format("{}: q = {} lies outside the baseline's q range [{}, {}]", where, q,
                                 r.empty() ? 0.0 : r.front().q_mean, r.empty() ? 0.0 : r.back().q_mean));
  if (hi->q_mean == q) {
    value = hi->S_mean;
    error = hi->S_sem;
    return;
  }
  const auto lo = hi - 1;
  const double t = (q - lo->q_mean) / (hi->q_mean - lo->q_mean);
  value = (1 - t) * lo->S_mean + t * hi->S_mean;
  error = std::sqrt((1 - t) * (1 - t) * lo->S_sem * lo->S_sem + t * t * hi->S_sem * hi->S_sem);
}

}  // namespace

Prepeak find_prepeak(const std::vector<SqBin>& bins, const Baseline& baseline, double q_min, double q_max,
                     const std::string& where) {
  std::vector<double> q, E, sigma;
  for (const SqBin& b : bins) {
    if (b.q_mean < q_min || b.q_mean > q_max) continue;
    double base = 0, base_err = 0;
    baseline_at(baseline, b.q_mean, where, base, base_err);
    q.push_back(b.q_mean);
    E.push_back(b.S_mean - base);
    sigma.push_back(std::sqrt(b.S_sem * b.S_sem + base_err * base_err));
  }
  Prepeak p;
  p.q_min = q_min;
  p.q_max = q_max;
  p.n_bins = q.size();
  if (q.size() < 3)
    throw InputError(fmt::format("{}: {} bins in q = [{}, {}]; a peak needs at least 3", where, q.size(), q_min, q_max));
  PeakMeasures m{};
  if (!measure(q, E, m))
    throw InputError(fmt::format("{}: no prepeak inside q = [{}, {}]: the largest excess over the baseline sits on an "
                                 "edge of the range, or its half height is not crossed on both sides; widen --q-range",
                                 where, q_min, q_max));
  p.q_peak = m.q_peak;
  p.height = m.height;
  p.fwhm = m.fwhm;
  p.excess = m.excess;
  // Uncertainties: the spread of the measures over draws of the bins within their errors.
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> g(0, 1);
  double s[4] = {0, 0, 0, 0}, s2[4] = {0, 0, 0, 0};
  int good = 0;
  std::vector<double> drawn(E.size());
  for (int t = 0; t < 1000; ++t) {
    for (std::size_t k = 0; k < E.size(); ++k) drawn[k] = E[k] + sigma[k] * g(rng);
    PeakMeasures d{};
    if (!measure(q, drawn, d)) continue;
    const double v[4] = {d.q_peak, d.height, d.fwhm, d.excess};
    for (int c = 0; c < 4; ++c) {
      s[c] += v[c];
      s2[c] += v[c] * v[c];
    }
    ++good;
  }
  if (good < 500)
    throw InputError(fmt::format("{}: the prepeak in q = [{}, {}] is not resolved by the bins' errors (defined in {} "
                                 "of 1000 draws within them)", where, q_min, q_max, good));
  double err[4];
  for (int c = 0; c < 4; ++c) {
    const double mean = s[c] / good;
    err[c] = std::sqrt(std::max(0.0, s2[c] / good - mean * mean));
  }
  p.q_peak_err = err[0];
  p.height_err = err[1];
  p.fwhm_err = err[2];
  p.excess_err = err[3];
  return p;
}

std::string prepeak_json(const Prepeak& p, const Baseline& b, const Provenance& prov) {
  nlohmann::ordered_json j;
  j["q_peak"] = p.q_peak;
  j["q_peak_err"] = p.q_peak_err;
  j["height"] = p.height;
  j["height_err"] = p.height_err;
  j["fwhm"] = p.fwhm;
  j["fwhm_err"] = p.fwhm_err;
  j["excess"] = p.excess;
  j["excess_err"] = p.excess_err;
  j["q_min"] = p.q_min;
  j["q_max"] = p.q_max;
  j["baseline"] = b.description;
  j["n_bins"] = p.n_bins;
  add_provenance(j, prov);
  return j.dump(2) + "\n";
}

LinearFit read_fit_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open for reading", path));
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(fmt::format("{}: not a JSON object (expected the JSON of jampack fit)", path));
  const auto value = [&](const char* key) {
    if (!j.contains(key)) throw InputError(fmt::format("{}: no key \"{}\" (expected the JSON of jampack fit)", path, key));
    if (!j[key].is_number() || !std::isfinite(j[key].get<double>()))
      throw InputError(fmt::format("{}: \"{}\" is not a finite number", path, key));
    return j[key].get<double>();
  };
  LinearFit f;
  f.A = value("A");
  f.A_err = value("A_err");
  f.B = value("B");
  f.B_err = value("B_err");
  f.cov_AB = value("cov_AB");
  return f;
}

}  // namespace jampack
