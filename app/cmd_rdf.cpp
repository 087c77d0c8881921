// jampack rdf INPUT -o OUT.csv: the radial distribution function (core/rdf.hpp) from the pair-
// distance histogram of the fast kernel (fast/rdf.hpp), gated by the reference, or of the reference.
#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/output.hpp"
#include "compare/coord_compare.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"
#include "core/window_counts.hpp"
#include "fast/rdf.hpp"
#include "reference/rdf.hpp"

namespace jampack::app {
namespace {

struct RdfArgs {
  std::string input, output, method = "fast";
  long frame = -1;
  double r_max = 0, dr = 0;
  int threads = 0, check = 4000;
};

void run_rdf(const RdfArgs& a, Provenance prov) {
  const auto t_start = std::chrono::steady_clock::now();
  io::check_output_location(a.output, "-o");
  const int threads = a.threads > 0 ? a.threads : omp_get_max_threads();
  io::ReadOptions ro;
  ro.frame = a.frame;
  ro.positions_only = true;
  const Snapshot s = io::read_snapshot(a.input, ro);
  prov.set_input(a.input, s.reader_notes);
  const std::size_t n = s.particles.size();
  if (n < 2) throw InputError(fmt::format("{}: {} particle(s); g(r) needs at least 2", a.input, n));
  // Defaults: r_max = 10 length units or just below half the smallest width; dr = r_max / 500.
  const double w_min = s.box.perpendicular_widths().minCoeff();
  const double r_max = a.r_max > 0 ? a.r_max : std::min(10.0, 0.49 * w_min);
  const double dr = a.dr > 0 ? a.dr : r_max / 500;
  const auto n_bins = static_cast<std::size_t>(std::llround(r_max / dr));
  if (n_bins < 1 || n_bins > 100000000)
    throw UsageError(fmt::format("--rmax {} / --dr {} gives {} bins; expected 1 to 1e8", r_max, dr, n_bins));
  // r_max between 1e-6 of the smallest width (below it the bins fall under the positions' rounding)
  // and half that width (a pair's minimum image is unique only below it).
  const double r_top = static_cast<double>(n_bins) * dr;
  if (!(r_top >= 1e-6 * w_min))
    throw UsageError(fmt::format("--rmax {}: expected at least 1e-6 of the box's smallest perpendicular width "
                                 "{:.6g}, i.e. >= {:.3g}", r_max, w_min, 1e-6 * w_min));
  if (!(r_top < 0.5 * w_min * (1 - 1e-9)))
    throw InputError(fmt::format("--rmax {} reaches half the smallest perpendicular width of {} ({:.6g} / 2 = "
                                 "{:.6g}): a pair's minimum image is not unique beyond it; expected a smaller "
                                 "--rmax or a larger packing (make_sq_input replicate)",
                                 r_top, a.input, w_min, 0.5 * w_min));
  if (!(s.periodic[0] && s.periodic[1] && s.periodic[2]))
    check_window_radii(s.box, s.periodic, {r_top}, a.input);  // its message for a bed open in z

  const auto t0 = std::chrono::steady_clock::now();
  const PairHistogram h = a.method == "fast" ? fast::pair_histogram(s.box, s.particles, dr, n_bins, threads)
                                             : reference::pair_histogram(s.box, s.particles, dr, n_bins, threads);
  const double t_count = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string gate = "reference kernel: no check needed";
  if (a.method == "fast" && a.check > 0) {
    const std::size_t m = compare::check_pair_histogram(s.box, s.particles, dr, n_bins, static_cast<std::size_t>(a.check), threads);
    gate = fmt::format("gate: fast and reference histograms identical on {} of the particles", m);
  } else if (a.method == "fast") {
    gate = "gate skipped (--check 0)";
  }
  const std::vector<double> g = radial_distribution(h, n, s.box);
  std::string text = prov.as_comment_lines();
  text += fmt::format("# g(r): pair_count = unordered pairs with |r_ij| in [r - dr/2, r + dr/2) (minimum image); "
                      "g = pair_count / (N (N-1)/2 * shell volume / V)\n"
                      "# N = {}, V = {:.17g}, dr = {:.17g}, r_max = {:.17g}, method {}; {}\n",
                      n, s.box.volume(), dr, static_cast<double>(n_bins) * dr, a.method, gate);
  text += "r,g,pair_count\n";
  for (std::size_t k = 0; k < n_bins; ++k)
    text += fmt::format("{:.17g},{:.17g},{}\n", (static_cast<double>(k) + 0.5) * dr, g[k], h.pairs[k]);
  write_text_file_atomically(a.output, text);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  fmt::print("jampack rdf: N = {}, {} bins of {:.6g} to r = {:.6g} -> {}\n", n, n_bins, dr,
             static_cast<double>(n_bins) * dr, a.output);
  fmt::print("  time: histogram {:.3f} s ({}, {} threads), total {:.3f} s; peak memory {:.3f} GB\n", t_count,
             a.method, threads, std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(),
             ru.ru_maxrss * 1024e-9);
}

}  // namespace

void add_rdf_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<RdfArgs>();
  CLI::App* c = app.add_subcommand(
      "rdf",
      "Radial distribution function g(r) of a periodic packing: the histogram of pair distances\n"
      "(minimum image) over its ideal-gas expectation for the whole box. The fast kernel (cell list)\n"
      "is checked against the reference (all pairs) on the packing or a sample of it before anything\n"
      "is written. Output CSV: r,g,pair_count (r the bin centre); # lines with provenance, N, V, dr.");
  c->add_option("input", args->input, "LAMMPS dump or data file, H5MD, or extended XYZ")->required()->check(CLI::ExistingFile);
  c->add_option("-o,--output", args->output, "output CSV")->required();
  c->add_option("--rmax", args->r_max, "largest distance (length; default min(10, 0.49 of the smallest width))")
      ->check(positive_number);
  c->add_option("--dr", args->dr, "bin width (length; default rmax / 500)")->check(positive_number);
  c->add_option("--frame", args->frame, "frame index (0-based; negative from the end)");
  c->add_option("--method", args->method, "fast (cell list, checked) or reference (all pairs, O(N^2))")
      ->check(CLI::IsMember({"fast", "reference"}));
  c->add_option("--check", args->check, "fast: particles of the gate's sample (default 4000; 0: no gate)")
      ->check(integer_in(0, 1 << 20));
  c->add_option("--threads", args->threads, "OpenMP threads (default: all)")->check(integer_in(1, max_threads));
  c->callback([args, provenance] { run_rdf(*args, provenance); });
}

}  // namespace jampack::app
