// jampack prepeak SQ.csv (--baseline REF_SQ.csv | --fit FIT.json) --q-range QMIN:QMAX -o PREPEAK.json:
// the prepeak of a frictional packing's S(q) over a baseline (core/sq_fit.hpp).
#include <fmt/format.h>

#include <memory>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/output.hpp"
#include "core/io/output_files.hpp"
#include "core/sq_fit.hpp"

namespace jampack::app {
namespace {

struct PrepeakArgs {
  std::string input, output, q_range, baseline, fit;
};

void run_prepeak(const PrepeakArgs& a, Provenance prov) {
  const auto [q_min, q_max] = parse_range(a.q_range, "--q-range", "QMIN:QMAX");
  if (q_min < 0)
    throw UsageError(fmt::format("--q-range '{}': |q| is >= 0; expected 0 <= QMIN < QMAX", a.q_range));
  if (a.baseline.empty() == a.fit.empty())
    throw UsageError("prepeak needs one baseline: --baseline REF_SQ.csv (a frictionless packing's S(q)) or --fit FIT.json "
                     "(jampack fit)");
  if (a.output.size() < 5 || a.output.substr(a.output.size() - 5) != ".json")
    throw UsageError(fmt::format("-o {}: prepeak writes JSON (PREPEAK.json)", a.output));
  io::check_output_location(a.output, "-o");
  const std::vector<SqBin> bins = read_binned_sq(a.input);
  prov.set_input(a.input);
  Baseline base;
  if (!a.fit.empty()) {
    base.is_fit = true;
    base.fit = read_fit_json(a.fit);
    base.description = fmt::format("fit A + B q ({})", a.fit);
  } else {
    base.is_fit = false;
    base.reference = read_binned_sq(a.baseline);
    base.description = fmt::format("S(q) of {}, interpolated linearly", a.baseline);
  }
  const Prepeak p = find_prepeak(bins, base, q_min, q_max, a.input);
  write_text_file_atomically(a.output, prepeak_json(p, base, prov));
  fmt::print("jampack prepeak: q_peak = {:.6g} +- {:.2g}, height = {:.4g} +- {:.2g}, FWHM = {:.4g} +- {:.2g}, excess = "
             "{:.4g} +- {:.2g} ({} bins in q = [{}, {}], baseline {}) -> {}\n",
             p.q_peak, p.q_peak_err, p.height, p.height_err, p.fwhm, p.fwhm_err, p.excess, p.excess_err, p.n_bins,
             q_min, q_max, base.description, a.output);
}

}  // namespace

void add_prepeak_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<PrepeakArgs>();
  CLI::App* c = app.add_subcommand(
      "prepeak",
      "The prepeak of a binned S(q) over a baseline (a frictionless packing's S(q), interpolated, or a\n"
      "linear fit): position and height (parabola through the largest excess and its neighbours),\n"
      "FWHM, integrated excess, each with an uncertainty from Monte Carlo draws of the bins within\n"
      "their errors. Output JSON: q_peak, q_peak_err, height, height_err, fwhm, fwhm_err, excess,\n"
      "excess_err, q_min, q_max, baseline.");
  c->add_option("input", args->input, "binned S(q) CSV (jampack sq -o)")->required()->check(CLI::ExistingFile);
  c->add_option("--baseline", args->baseline, "reference binned S(q) CSV")->check(CLI::ExistingFile);
  c->add_option("--fit", args->fit, "linear baseline: the JSON of jampack fit")->check(CLI::ExistingFile);
  c->add_option("--q-range", args->q_range, "QMIN:QMAX, the bins searched (inverse length)")->required();
  c->add_option("-o,--output", args->output, "output JSON")->required();
  c->callback([args, provenance] { run_prepeak(*args, provenance); });
}

}  // namespace jampack::app
