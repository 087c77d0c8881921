#include "core/sq_fit.hpp"

#include <fmt/format.h>
#include <gsl/gsl_fit.h>

#include <cmath>
#include <fstream>
#include <sstream>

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
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(c));
      continue;
    }
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string fit_json(const LinearFit& f, const Provenance& p) {
  return fmt::format(
      "{{\n  \"A\": {:.17g},\n  \"A_err\": {:.17g},\n  \"B\": {:.17g},\n  \"B_err\": {:.17g},\n  \"cov_AB\": {:.17g},\n"
      "  \"chi2_dof\": {:.17g},\n  \"q_min\": {:.17g},\n  \"q_max\": {:.17g},\n  \"n_bins\": {},\n  \"n_vectors\": {},\n"
      "  \"skipped_bins\": {},\n  \"model\": \"S = A + B q, weights 1 / S_sem^2 (gsl_fit_wlinear)\",\n"
      "  \"program\": {}, \"version\": {}, \"command_line\": {}, \"input\": {}, \"input_checksum\": {}\n}}\n",
      f.A, f.A_err, f.B, f.B_err, f.cov_AB, f.chi2_dof, f.q_min, f.q_max, f.n_bins, f.n_vectors, f.skipped,
      json_string(p.program), json_string(p.version), json_string(p.command_line), json_string(p.input_path),
      json_string(p.input_checksum));
}

}  // namespace jampack
