// jampack coord INPUT --W 8,16,32 -o OUT.csv: coordination in spherical windows (core/window_counts.hpp),
// exact integers from the fast kernel (fast/window_counts.hpp) gated by the reference on a sample of
// the packing (compare/coord_compare.hpp), or from the reference itself.
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <memory>
#include <numbers>
#include <sstream>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/output.hpp"
#include "analysis/coordination.hpp"
#include "analysis/coordination_output.hpp"
#include "core/errors.hpp"
#include "core/memory.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"

namespace jampack::app {
namespace {

struct CoordArgs {
  std::string input, output, method = "fast", slab, W = "8,16,32";
  FrameChoice frame;
  double sigma = 0, phi = 0;
  bool count_self = false;
  int threads = 0, check = 256;
};

std::vector<double> parse_windows(const std::string& list) {
  std::vector<double> W;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    double w = 0;
    if (!io::parse_double(item, w) || !std::isfinite(w) || !(w > 0))
      throw UsageError(fmt::format("--W '{}': expected window diameters (in sigma) as positive numbers separated "
                                   "by commas, e.g. 8,16,32", list));
    if (std::find(W.begin(), W.end(), w) != W.end())
      throw UsageError(fmt::format("--W '{}': {} is given twice; expected each window diameter once", list, item));
    W.push_back(w);
  }
  if (W.empty()) throw UsageError("--W: no window given; e.g. --W 8,16,32");
  return W;
}

// The value's shortest exact text ("8", "16.5") for column names.
std::string label(double w) { return fmt::format("{}", w); }

void run_coord(const CoordArgs& a, Provenance prov) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::vector<double> W = parse_windows(a.W);
  analysis::CoordinationParams params;
  params.W = W;
  params.sigma = a.sigma;
  params.phi = a.phi;
  params.count_self = a.count_self;
  if (!a.slab.empty()) params.slab = parse_slab(a.slab);
  params.slab_label = a.slab;
  params.method = analysis::parse_method(a.method, "--method");
  params.threads = a.threads;
  params.check = static_cast<std::size_t>(a.check);
  params.check_name = "--check";
  const analysis::Coordination coordination(params);
  analysis::CoordinationOutput::Format format;
  if (!analysis::CoordinationOutput::format_of(a.output, format))
    throw UsageError(fmt::format("-o {}: coord writes CSV (OUT.csv), extended XYZ (OUT.xyz, one frame per input frame, "
                                 "the rows' particles with properties n_W<W>:I:1 and c_W<W>:R:1 for OVITO) or H5MD "
                                 "(OUT.h5: the rows' particles with elements /particles/all/n_W<W>, c_W<W>)", a.output));
  if (format == analysis::CoordinationOutput::Format::h5md && a.frame.all && !a.slab.empty())
    throw UsageError(fmt::format("-o {}: an H5MD trajectory holds the same particles in every frame, and a slab's change "
                                 "from frame to frame; write --slab with --frame all as CSV or extended XYZ", a.output));
  analysis::CoordinationOutput output(a.output, format, "-o");
  const int threads = threads_or_all(a.threads);

  // The frames: one (--frame K), or every frame of the file (--frame all).
  const bool all = a.frame.all;
  const std::vector<long> frames = frames_to_read(a.frame, a.input, [&](long k) {
    io::ReadOptions count;
    count.frame = k;
    count.positions_only = true;
    return io::read_snapshot(a.input, count);
  });
  prov.set_input(a.input);
  std::string summaries;
  double t_count = 0, t_check = 0;
  std::size_t n = 0;
  bool open_z_seen = false;
  for (const long frame : frames) {
    io::ReadOptions ro;
    ro.frame = frame;
    const Snapshot s = io::read_snapshot(a.input, ro);
    prov.add_notes(s.reader_notes);
    const std::string prefix = all ? fmt::format("{},{},", frame, s.step) : std::string();
    const std::string where = all ? fmt::format("# frame {} (step {}): ", frame, s.step) : std::string("# ");
    n = s.particles.size();
    const analysis::CoordinationResult res = coordination.compute(s, a.input);
    const std::vector<std::size_t>& rows = res.rows;
    const double sigma = res.sigma, phi = res.phi;
    open_z_seen = open_z_seen || res.open_z;
    t_count += res.seconds_count;
    t_check += res.seconds_check;
    const std::string& gate = res.gate;  // (the CLI names --check)
    summaries += fmt::format("{}sigma = {:.17g} ({}), phi = {:.17g} ({}), N = {}, rows = {}{}, method {}; {}\n", where, sigma,
                        a.sigma > 0 ? "--sigma" : "mean diameter", phi,
                        a.phi > 0 ? "--phi" : (a.slab.empty() ? "of the packing" : "of the slab's centres"), n,
                        rows.size(), a.slab.empty() ? "" : " (centres with " + a.slab + " in z)", a.method, gate);
    // The periodic cell (LAMMPS bounds and tilts), for figures that draw its outline.
    summaries += fmt::format("{}box: xlo xhi ylo yhi zlo zhi xy xz yz = {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} "
                             "{:.17g} {:.17g}\n",
                             where, s.box.xlo(), s.box.xhi(), s.box.ylo(), s.box.yhi(), s.box.zlo(), s.box.zhi(), s.box.xy(),
                             s.box.xz(), s.box.yz());
    for (std::size_t k = 0; k < W.size(); ++k) {
      const analysis::WindowStatistics& st = res.statistics[k];
      summaries += fmt::format("{}W = {}: mean c {:.8f}, standard deviation {:.6g}, fraction outside 1 +- 0.01: {:.6g}\n",
                          where, label(W[k]), st.mean, st.standard_deviation, st.fraction_outside);
    }
    output.add_frame(s, res, W, prefix, prov,
                     fmt::format("n_W = number of {}particle centres j with |r_ij| < W sigma / 2 (minimum image); "
                                 "c_W = n_W / (phi W^3); sigma = {:.17g}, phi = {:.17g}",
                                 a.count_self ? "" : "other ", sigma, phi));
  }  // frames
  std::string text = prov.as_comment_lines();
  text += fmt::format("# coordination in spherical windows: n_W = number of {}particle centres j with |r_ij| < W sigma / 2 "
                      "(minimum image{}){}; c_W = n_W / (phi W^3)\n",
                      a.count_self ? "" : "other ", open_z_seen ? " in x and y; z open" : "",
                      a.count_self ? ", the centre itself included (--count-self)" : "");
  text += summaries;
  text += all ? "frame,step,id,x,y,z,radius" : "id,x,y,z,radius";
  for (double w : W) text += fmt::format(",n_W{0},c_W{0}", label(w));
  text += "\n";
  output.finish(text);
  fmt::print("jampack coord: N = {}, W = {}, {} frame{} -> {}\n", n, a.W, frames.size(), frames.size() == 1 ? "" : "s",
             a.output);
  fmt::print("  time: count {:.3f} s ({}, {} threads), check {:.3f} s, total {:.3f} s; peak memory {:.3f} GB\n",
             t_count, a.method, threads, t_check,
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(), peak_memory_gb());
}

}  // namespace

void add_coord_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<CoordArgs>();
  CLI::App* c = app.add_subcommand(
      "coord",
      "Coordination in spherical windows: for each particle the number n_W of other centres within\n"
      "W sigma / 2 (minimum image; a box periodic in x and y, z periodic or open as in a bed) and\n"
      "c_W = n_W / (phi W^3), exact integers.\n"
      "The fast kernel (cell rows, bulk prefix sums) is checked against the reference on a sample of\n"
      "the packing before anything is written. Output CSV: id,x,y,z,radius,n_W<W>,c_W<W>,...; # lines with\n"
      "provenance, sigma, phi and per W the mean, standard deviation and fraction outside 1 +- 0.01.");
  c->add_option("input", args->input, "LAMMPS dump or data file, H5MD, or extended XYZ")->required()->check(CLI::ExistingFile);
  c->add_option("-o,--output", args->output, "output: CSV, extended XYZ (.xyz) or H5MD (.h5)")->required();
  c->add_option("--W", args->W, "window diameters in units of sigma, comma-separated (default 8,16,32)");
  c->add_option("--sigma", args->sigma, "the diameter unit (length; default: the mean diameter)")->check(positive_number);
  c->add_option("--phi", args->phi, "packing fraction of the normalisation (default: of the packing, or of the slab)")
      ->check(positive_number)
      ->check(CLI::Validator(
          [](std::string& v) {
            double x = 0;
            return io::parse_double(v, x) && x <= 1 ? std::string()
                                                    : fmt::format("--phi {}: a packing fraction is at most 1", v);
          },
          "PHI in (0, 1]"));
  c->add_flag("--count-self", args->count_self, "count the centre itself in n_W");
  c->add_option("--slab", args->slab, "only rows for centres with Z0 <= z < Z1 (Z0:Z1), phi of that slab");
  add_frame_option(c, args->frame, "every frame, with columns frame,step first");
  c->add_option("--method", args->method, "fast (cell rows, checked) or reference (all pairs, O(N^2))")
      ->check(CLI::IsMember({"fast", "reference"}));
  c->add_option("--check", args->check, "fast: particles the reference recounts before writing (default 256; 0: none)")
      ->check(integer_in(0, 1 << 20));
  c->add_option("--threads", args->threads, "OpenMP threads (default: all)")->check(integer_in(1, max_threads));
  c->callback([args, provenance] { run_coord(*args, provenance); });
}

}  // namespace jampack::app
