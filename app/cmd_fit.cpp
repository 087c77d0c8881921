// jampack fit SQ.csv --q-range QMIN:QMAX -o FIT.json: the weighted linear fit S = A + B q of a
// binned S(q) at low q (core/sq_fit.hpp).
#include <fmt/format.h>

#include <memory>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/output.hpp"
#include "core/io/output_files.hpp"
#include "core/sq_fit.hpp"

namespace jampack::app {
namespace {

struct FitArgs {
  std::string input, output, q_range;
};

void run_fit(const FitArgs& a, Provenance prov) {
  const auto [q_min, q_max] = parse_range(a.q_range, "--q-range", "QMIN:QMAX");
  if (q_min < 0)
    throw UsageError(fmt::format("--q-range '{}': |q| is >= 0; expected 0 <= QMIN < QMAX", a.q_range));
  if (a.output.size() < 5 || a.output.substr(a.output.size() - 5) != ".json")
    throw UsageError(fmt::format("-o {}: fit writes JSON (FIT.json)", a.output));
  io::check_output_location(a.output, "-o");
  const std::vector<SqBin> bins = read_binned_sq(a.input);
  prov.set_input(a.input);
  const LinearFit f = fit_linear(bins, q_min, q_max, a.input);
  write_text_file_atomically(a.output, fit_json(f, prov));
  fmt::print("jampack fit: S = A + B q over q = [{}, {}] ({} bins, {} vectors{}): A = {:.6g} +- {:.2g}, B = {:.6g} +- "
             "{:.2g}, chi2/dof = {:.3g} -> {}\n",
             q_min, q_max, f.n_bins, f.n_vectors, f.skipped ? fmt::format(", {} bins of one vector left out", f.skipped) : "",
             f.A, f.A_err, f.B, f.B_err, f.chi2_dof, a.output);
}

}  // namespace

void add_fit_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* c = app.add_subcommand(
      "fit",
      "Weighted least-squares line S = A + B q through the bins of a binned S(q) (jampack sq -o) with\n"
      "QMIN <= q_mean <= QMAX, weights 1 / S_sem^2 (GSL): A, B, their standard errors and covariance,\n"
      "chi^2 per degree of freedom. Output JSON with the keys A, A_err, B, B_err, cov_AB, chi2_dof,\n"
      "q_min, q_max, n_bins, n_vectors.");
  c->add_option("input", args->input, "binned S(q) CSV (q_mean,S_mean,S_sem,n_vectors)")->required()->check(CLI::ExistingFile);
  c->add_option("--q-range", args->q_range, "QMIN:QMAX, the bins fitted (inverse length)")->required();
  c->add_option("-o,--output", args->output, "output JSON")->required();
  c->callback([args, provenance] { run_fit(*args, provenance); });
}

}  // namespace jampack::app
