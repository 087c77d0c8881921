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
#include "analysis/rdf.hpp"
#include "core/errors.hpp"
#include "core/memory.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"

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
  analysis::RdfParams params;
  params.r_max = a.r_max;
  params.dr = a.dr;
  params.method = analysis::parse_method(a.method, "--method");
  params.threads = a.threads;
  params.check = static_cast<std::size_t>(a.check);
  params.check_name = "--check";
  const analysis::RDF rdf(params);
  io::check_output_location(a.output, "-o");
  const int threads = threads_or_all(a.threads);
  io::ReadOptions ro;
  ro.frame = a.frame;
  ro.positions_only = true;
  const Snapshot s = io::read_snapshot(a.input, ro);
  prov.set_input(a.input, s.reader_notes);
  const analysis::RdfResult res = rdf.compute(s, a.input);
  std::string text = prov.as_comment_lines();
  text += fmt::format("# g(r): pair_count = unordered pairs with |r_ij| in [r - dr/2, r + dr/2) (minimum image); "
                      "g = pair_count / (N (N-1)/2 * shell volume / V)\n"
                      "# N = {}, V = {:.17g}, dr = {:.17g}, r_max = {:.17g}, method {}; {}\n",
                      res.n, res.volume, res.dr, res.r_max, a.method, res.gate);
  text += "r,g,pair_count\n";
  for (std::size_t k = 0; k < res.r.size(); ++k)
    text += fmt::format("{:.17g},{:.17g},{}\n", res.r[k], res.g[k], res.histogram.pairs[k]);
  write_text_file_atomically(a.output, text);
  fmt::print("jampack rdf: N = {}, {} bins of {:.6g} to r = {:.6g} -> {}\n", res.n, res.r.size(), res.dr, res.r_max,
             a.output);
  fmt::print("  time: histogram {:.3f} s ({}, {} threads), total {:.3f} s; peak memory {:.3f} GB\n",
             res.seconds_histogram, a.method, threads,
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(), peak_memory_gb());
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
