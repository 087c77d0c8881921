// jampack report DIR [-o OUT]: S(q), the low-q fit, the prepeak, coordination at W = 8, 16, 32,
// g(r), thermo and trajectory plots of a folder of packings or of a `jampack run` output, as
// jampack commands and tools/*.py run one after another (analysis/report.hpp plans and runs them).
// The report is built in a temporary folder next to OUT and renamed into place when every step
// has run, so OUT is either the previous report or the new one.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "analysis/report.hpp"
#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/exit_codes.hpp"

namespace jampack::app {
namespace fs = std::filesystem;
namespace {

struct ReportArgs {
  std::string dir, output, windows = "8,16,32", fit_range = "1:4", prepeak_range = "0:1.5", baseline;
  int threads = 0;
};

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("report: cannot find the jampack executable (/proc/self/exe)");
  return p.string();
}

// --W as window diameters.
std::vector<double> report_windows(const ReportArgs& a) {
  std::vector<double> W;
  std::string rest = a.windows;
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    double w = 0;
    if (!io::parse_double(rest.substr(0, comma), w) || !std::isfinite(w) || w <= 0)
      throw UsageError(fmt::format("--W {}: expected positive window diameters (units of sigma), comma-separated", a.windows));
    W.push_back(w);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  return W;
}

// The report ends with the status of its first failed step (app/exit_codes.hpp).
[[noreturn]] void throw_first_failure(const std::string& out, const analysis::ReportStepCounts& c) {
  const std::string what = fmt::format("report {}: {} step(s) failed (index.html and logs/ say which); the first exited {}",
                                       out, c.failed, c.first_failure);
  switch (c.first_failure) {
    case exit_input_error: throw InputError(what);
    case exit_numerical_error: throw NumericalError(what);
    case exit_resource_error: throw ResourceError(what);
    case exit_check_failed: throw CheckFailed(what);
    case exit_output_error: throw OutputError(what);
    case exit_usage: throw UsageError(what);
    default: throw std::runtime_error(what);
  }
}

void report(const ReportArgs& a, const Provenance& prov) {
  analysis::ReportSettings s;
  s.output = analysis::check_report_folders(a.dir, a.output);
  if (!a.baseline.empty()) {
    try {
      analysis::check_report_baseline(a.baseline);
    } catch (const InputError& e) {
      throw InputError(fmt::format("--baseline: {}", e.what()));
    }
  }
  s.source = a.dir;
  s.windows = report_windows(a);
  s.fit_range = parse_range(a.fit_range, "--fit-range", "QMIN:QMAX");
  s.prepeak_range = parse_range(a.prepeak_range, "--prepeak-range", "QMIN:QMAX");
  s.baseline = a.baseline;
  s.threads = a.threads;
  s.jampack = self_executable();
  s.tools = JAMPACK_TOOLS_DIR;
  s.command_line = prov.command_line;
  analysis::Report r = analysis::plan_report(s);
  for (const analysis::ReportPacking& k : r.packings)
    fmt::print("jampack report: {} (N = {}, sigma = {:.6g}, phi = {:.6g})\n", k.name, k.n, k.sigma, k.phi);
  // Built in a fresh temporary folder beside OUT, renamed into place at the end.
  const std::string work = fmt::format("{}.tmp-{}", s.output, ::getpid());
  const analysis::ReportStepCounts c =
      analysis::run_report_steps(r, work, s.output, [](const std::string& line) { fmt::print("jampack report: {}\n", line); });
  analysis::put_report_in_place(work, s.output);
  fmt::print("jampack report: {} packing{}, {} steps ({} failed, {} without a finding) -> {}/index.html\n", r.packings.size(),
             r.packings.size() == 1 ? "" : "s", r.steps.size(), c.failed, c.findings, s.output);
  if (c.failed > 0) throw_first_failure(s.output, c);
}

}  // namespace

void add_report_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* c = app.add_subcommand(
      "report",
      "The analysis of a folder of packings, or of a jampack run output (thermo.csv, final.h5,\n"
      "snapshots.h5), as ordinary jampack commands run one after another: per packing S(q), the fit\n"
      "S = A + B q, the prepeak over that line (or over --baseline), coordination at W = 8, 16, 32\n"
      "(those that fit the box), g(r), and their figures; every packing's S(q) and g(r) overlaid;\n"
      "for a run folder the thermo time line and S(q) of every snapshot. OUT/index.html links every\n"
      "figure and file and tabulates the numbers; OUT/commands.sh runs the same commands again.\n"
      "Exit 0 when every step succeeded (a prepeak not found is a finding, not a failure), else the\n"
      "exit status of the first step that failed.");
  c->add_option("dir", args->dir, "folder of packing files, or a jampack run output")->required();
  c->add_option("-o,--output", args->output, "report folder (default DIR/report; replaced when the new report is complete)");
  c->add_option("--W", args->windows, "window diameters in units of sigma (default 8,16,32)");
  c->add_option("--fit-range", args->fit_range, "q sigma range of the fit S = A + B q (default 1:4)");
  c->add_option("--prepeak-range", args->prepeak_range, "q sigma range searched for the prepeak (default 0:1.5)");
  c->add_option("--baseline", args->baseline, "binned S(q) CSV of a frictionless packing: the prepeak's baseline "
                                              "(default: the fit line)");
  c->add_option("--threads", args->threads, "OpenMP threads of each command (default: all)")->check(integer_in(1, max_threads));
  c->callback([args, provenance] { report(*args, provenance); });
}

}  // namespace jampack::app
