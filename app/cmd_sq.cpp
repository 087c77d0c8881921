// jampack sq: the static structure factor of one frame.
#include <sys/resource.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/exit_codes.hpp"
#include "app/output.hpp"
#include "analysis/structure_factor.hpp"
#include "core/binning.hpp"
#include "core/errors.hpp"
#include "core/memory.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"

namespace jampack::app {
namespace {

struct SqArgs {
  std::string input, output, per_vector, plot, method = "fast", slab, from;
  FrameChoice frame;
  double q_max = 0, dq = 0, tol = 1e-6, max_memory_gb = 0;
  std::string upsampling = "auto";
  int fold = 1, threads = 0;
  std::size_t check = 8;
  bool two_d = false;
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void progress(const std::string& msg) {
  if (isatty(fileno(stderr))) std::fprintf(stderr, "jampack sq: %s\n", msg.c_str());
}

// "auto" -> 0 (fast::SqOptions: automatic choice), else a number > 1.
double parse_upsampling(const std::string& s) {
  if (s == "auto") return 0;
  try {
    std::size_t used;
    const double v = std::stod(s, &used);
    if (used != s.size() || !(v > 1) || !std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::logic_error&) {
    throw UsageError(fmt::format("--upsampling '{}': expected auto or a number > 1 (e.g. 2, 1.25)", s));
  }
}

// Returns the step of the frame read.
std::int64_t run_sq(const SqArgs& a, Provenance prov) {
  // Everything the command line can get wrong is refused before any work (values out of range
  // are refused by the option validators, the parameters by the StructureFactor's constructor).
  analysis::StructureFactorParams params;
  params.upsampling = parse_upsampling(a.upsampling);
  if (a.method != "fast" && a.method != "reference")
    throw UsageError(fmt::format("--method '{}': expected 'fast' or 'reference'", a.method));
  params.method = analysis::parse_method(a.method, "--method");
  if (!a.slab.empty() && !a.two_d)
    throw UsageError("--slab selects the particles of a bed for the 2D (q_z = 0) S(q); add --2d");
  if (!a.slab.empty()) params.slab = parse_slab(a.slab);
  params.slab_label = a.slab;  // the provenance line keeps the text as given
  params.q_max = a.q_max;
  params.dq = a.dq;
  params.tol = a.tol;
  params.fold = a.fold;
  params.dims = a.two_d ? 2 : 3;
  params.threads = a.threads;
  params.memory_limit_gb = a.max_memory_gb;
  params.check = a.check;
  const analysis::StructureFactor sq(params);
  io::check_output_location(a.output, "-o");
  if (!a.per_vector.empty()) io::check_output_location(a.per_vector, "--per-vector");
  if (!a.plot.empty()) io::check_output_location(a.plot, "--plot");
  if (a.per_vector == a.output || a.plot == a.output || (!a.plot.empty() && a.plot == a.per_vector))
    throw UsageError(fmt::format("-o, --per-vector and --plot must be different files, found '{}' twice",
                                 a.per_vector == a.output ? a.output : a.plot));
  const auto t_start = Clock::now();

  auto t0 = Clock::now();
  progress(fmt::format("reading {}", a.input));
  io::ReadOptions ro;
  ro.frame = a.frame.index;
  ro.positions_only = true;
  Snapshot snap = a.from.empty() ? io::read_snapshot(a.input, ro)
                                 : io::read_snapshot(a.input, io::parse_format(a.from), ro);
  prov.set_input(a.input, snap.reader_notes);
  const double t_read = since(t0);

  const FractionalPoints pts = analysis::structure_factor_points(snap.box, snap.particles, params);
  snap.particles = Particles{};  // only the fractional copy is used from here (N = 1e7: -0.3 GB peak)
  const analysis::StructureFactorResult r = sq.compute(snap.box, pts, a.input, progress);
  for (const std::string& line : r.provenance) prov.extra.push_back(line);

  t0 = Clock::now();
  // Every output is written to its temporary and renamed into place only when all are complete:
  // a failed plot leaves no CSV behind, and existing files are kept.
  io::TemporaryOutput csv(a.output);
  write_text_file(csv.temporary(), a.output, binned_sq_csv(r.bins, prov));
  std::unique_ptr<io::TemporaryOutput> per_vector, png;
  if (!a.per_vector.empty()) {
    per_vector = std::make_unique<io::TemporaryOutput>(a.per_vector);
    write_text_file(per_vector->temporary(), a.per_vector, per_vector_sq_csv(r.vectors, r.S, prov));
  }
  if (!a.plot.empty()) {
    png = std::make_unique<io::TemporaryOutput>(a.plot);
    plot_sq(csv.temporary(), png->temporary(), a.plot, a.output);
  }
  csv.commit();
  if (per_vector) per_vector->commit();
  if (png) png->commit();
  const double t_write = since(t0);
  const fast::SqReport& rep = r.report;
  fmt::print("jampack sq: N = {}, {} vectors (|q| <= {:.4g}), {} bins -> {}\n", r.n_points,
             2 * r.vectors.size(), r.q_max, r.bins.size(), a.output);
  if (params.method == analysis::Method::fast)
    fmt::print("  kernel w = {}, grid {}x{}x{}, predicted max |dS| <= {:.2g}\n", rep.kernel.width,
               rep.grid[0], rep.grid[1], rep.grid[2], rep.predicted_error);
  fmt::print("  time: read {:.3f} s, {} {:.3f} s{} (sort {:.3f}, spread {:.3f}, fft {:.3f}, "
             "deconvolve {:.3f}), spot check {:.3f} s, write/plot {:.3f} s, total {:.3f} s; peak "
             "memory {:.3f} GB\n",
             t_read, a.method, r.seconds_compute,
             r.attempts > 1 ? fmt::format(" in {} attempts, the last", r.attempts) : "",
             rep.seconds_sort, rep.seconds_spread, rep.seconds_fft, rep.seconds_deconvolve,
             r.seconds_check, t_write, since(t_start), peak_memory_gb());
  return snap.step;
}

std::vector<std::string> read_binned_sq_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// --frame all: S(q) of every frame (as for one frame, each with its own gate), merged into one
// table frame,step,q_mean,S_mean,S_sem,n_vectors; each frame's # lines prefixed by its frame.
void run_sq_all_frames(const SqArgs& a, const Provenance& prov) {
  if (!a.per_vector.empty() || !a.plot.empty())
    throw UsageError("--frame all writes one table of every frame: --per-vector and --plot take one frame (--frame K)");
  io::check_output_location(a.output, "-o");
  const std::vector<long> frames = frames_to_read(a.frame, a.input, [&](long k) {
    io::ReadOptions count;
    count.frame = k;
    count.positions_only = true;
    return a.from.empty() ? io::read_snapshot(a.input, count) : io::read_snapshot(a.input, io::parse_format(a.from), count);
  });
  std::string comments, rows;
  for (const long k : frames) {
    io::TemporaryOutput part(fmt::format("{}.frame{}", a.output, k));
    SqArgs one = a;
    one.frame = FrameChoice{k, false};
    one.output = part.temporary();
    const std::int64_t step = run_sq(one, prov);
    for (const std::string& line : read_binned_sq_lines(part.temporary())) {
      if (line.empty()) continue;
      if (line[0] == '#') {
        if (k == 0 || line.rfind("# command", 0) != 0) comments += fmt::format("# frame {} (step {}): {}\n", k, step, line.substr(2));
      } else if (line != "q_mean,S_mean,S_sem,n_vectors") {
        rows += fmt::format("{},{},{}\n", k, step, line);
      }
    }
  }
  write_text_file_atomically(a.output, prov.as_comment_lines() + comments + "frame,step,q_mean,S_mean,S_sem,n_vectors\n" + rows);
  fmt::print("jampack sq: {} frames -> {}\n", frames.size(), a.output);
}

}  // namespace

void add_sq_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<SqArgs>();
  CLI::App* sq = app.add_subcommand(
      "sq",
      "Static structure factor S(q) = |sum_j exp(-i q.r_j)|^2 / N on the reciprocal lattice of\n"
      "the periodic (triclinic) box: every q = h b1 + k b2 + l b3 with 0 < |q| <= qmax, binned\n"
      "by |q|. q is in inverse input length units. The fast method (type-1 NUFFT, ES kernel) keeps\n"
      "the absolute error of every S value below --tol and checks itself against the direct sum\n"
      "on a few vectors; --method reference is the direct sum (O(N x vectors)).\n"
      "Output CSV: q_mean,S_mean,S_sem,n_vectors (q_mean: mean |q| of the bin's vectors;\n"
      "n_vectors counts q and -q; S_sem over independent vectors). Lines starting with # hold\n"
      "provenance.");
  sq->add_option("input", args->input, "LAMMPS dump or data file, H5MD, or extended XYZ")
      ->required()
      ->check(CLI::ExistingFile);
  sq->add_option("-o,--output", args->output, "binned S(q), CSV")->required();
  add_frame_option(sq, args->frame, "every frame in one table with frame,step first");
  sq->add_option("--from", args->from, "input format: dump, data, h5md, xyz (default: extension)");
  sq->add_option("--qmax", args->q_max,
                 "largest |q| (default: 3.2 pi rho^(1/3), past the primary peak and its first "
                 "minimum, capped at Miller index 127)")
      ->check(positive_number);
  sq->add_option("--dq", args->dq, "bin width in |q| (default: 2 pi / longest box edge)")
      ->check(positive_number);
  sq->add_option("--tol", args->tol, "absolute error bound on each S value (fast method)")
      ->default_val(1e-6)
      ->check(positive_number);
  sq->add_option("--method", args->method, "fast (NUFFT) or reference (direct sum)")
      ->default_val("fast");
  sq->add_option("--per-vector", args->per_vector,
                 "also write every vector: h,k,l,qx,qy,qz,q,S (both q and -q)");
  sq->add_flag("--2d", args->two_d,
               "2D S(q) with q_z = 0 on the in-plane reciprocal lattice (wall-bounded beds)");
  sq->add_option("--slab", args->slab, "with --2d: only particles with Z0 <= z < Z1 (Z0:Z1)");
  sq->add_option("--fold", args->fold,
                 "full-range S(q) cheaply: every vector up to qmax/M, and above it only the "
                 "sub-lattice q = M (h,k,l) b, from (M s) mod 1 on an M-times smaller grid")
      ->default_val(1)
      ->check(integer_in(1, 1 << 20));
  sq->add_option("--upsampling", args->upsampling,
                 "fine grid / modes: auto (default: 2, or 3 where the grid is small next to the "
                 "points, so a narrower kernel is cheaper), or a number > 1, e.g. 1.25 (about 4x "
                 "less memory than 2, wider kernel, tol >= ~1e-8)")
      ->default_val("auto");
  sq->add_option("--max-memory", args->max_memory_gb,
                 "refuse if the fast method would need more (GB; default 90% of available)")
      ->check(positive_number);
  sq->add_option("--check", args->check,
                 "spot-check this many vectors against the direct sum (0: none)")
      ->default_val(8)
      ->check(integer_in(0, 1 << 20));
  sq->add_option("--threads", args->threads, "OpenMP threads (default: all)")
      ->check(integer_in(1, max_threads));
  sq->add_option("--plot", args->plot, "also plot S(q) to this PNG (matplotlib)");
  sq->callback([args, provenance] {
    if (args->threads > 0) omp_set_num_threads(args->threads);
    if (args->frame.all)
      run_sq_all_frames(*args, provenance);
    else
      run_sq(*args, provenance);
  });
}

}  // namespace jampack::app
