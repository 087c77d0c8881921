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
#include "compare/sq_checked.hpp"
#include "compare/sq_compare.hpp"
#include "core/binning.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"
#include "fast/structure_factor.hpp"
#include "reference/structure_factor.hpp"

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
  // are refused by the option validators).
  const double upsampling = parse_upsampling(a.upsampling);
  if (a.method != "fast" && a.method != "reference")
    throw UsageError(fmt::format("--method '{}': expected 'fast' or 'reference'", a.method));
  if (!a.slab.empty() && !a.two_d)
    throw UsageError("--slab selects the particles of a bed for the 2D (q_z = 0) S(q); add --2d");
  double z0 = 0, z1 = 0;
  if (!a.slab.empty()) std::tie(z0, z1) = parse_slab(a.slab);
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

  const int dims = a.two_d ? 2 : 3;
  const FractionalPoints pts = fractional_points(snap.box, snap.particles, dims, z0, z1);
  snap.particles = Particles{};  // only the fractional copy is used from here (N = 1e7: -0.3 GB peak)
  if (pts.size() == 0)
    throw InputError(fmt::format("{}: no particles {}", a.input,
                                 a.slab.empty() ? "in the file" : "in the slab " + a.slab));
  const double q_max = a.q_max > 0 ? a.q_max : default_q_max(snap.box, pts.size(), dims);
  // --fold M: every vector up to q_max / M, and the sub-lattice M (h,k,l) b above it; both on
  // grids of the same size.
  const QVectorSet low = half_space_vectors(snap.box, q_max / a.fold, dims, 1);
  const QVectorSet high =
      a.fold > 1 ? half_space_vectors(snap.box, q_max, dims, a.fold) : QVectorSet{};
  const QVectorSet set = a.fold > 1 ? concatenate(low, high) : low;
  if (set.size() == 0)
    throw UsageError(fmt::format(
        "no wavevector of {}'s reciprocal lattice has 0 < |q| <= {:.6g}{}; the shortest reciprocal basis vector has |q| = "
        "{:.6g} (raise --qmax{})",
        a.input, q_max / a.fold, a.fold > 1 ? fmt::format(" (--qmax / --fold), nor a multiple of {} below --qmax", a.fold) : "",
        reciprocal_basis(snap.box, dims).colwise().norm().head(dims).minCoeff(),
        a.fold > 1 ? " or lower --fold" : ""));
  const double dq = a.dq > 0 ? a.dq : default_bin_width(snap.box, dims);

  prov.extra.push_back(fmt::format("structure factor: {}D, N = {}{}, q_max = {:.17g}, dq = {:.17g}, "
                                   "fold = {}, vectors (half space) = {}",
                                   dims, pts.size(),
                                   a.slab.empty() ? "" : " in slab " + a.slab, q_max, dq, a.fold,
                                   set.size()));
  prov.extra.push_back("S(q) = |sum_j exp(-i q.r_j)|^2 / N; q = 0 excluded; S(-q) = S(q)");

  std::vector<double> S;
  fast::SqReport rep;
  double s_bound_guess = fast::SqOptions{}.s_bound_guess;
  const double t_compute_start = since(t_start);
  if (a.method == "reference") {
    progress(fmt::format("direct sum over {} vectors x {} particles", set.size(), pts.size()));
    S = reference::structure_factor(pts, set);
    prov.extra.push_back("method: reference (direct sum, double precision)");
  } else {
    progress(fmt::format("NUFFT over {} vectors x {} particles, tol {:.1e}", set.size(),
                         pts.size(), a.tol));
    prov.extra.push_back(fmt::format("method: fast, absolute tolerance per S value {:.3g}", a.tol));
  }
  double t_check = 0;
  int attempts = 0;
  if (a.method == "fast") {
    // The fast method with its own bound, then the gate on --check vectors (the strongest peaks
    // first), repeating with a larger image bound if the gate finds an error above tol
    // (compare/sq_checked.hpp).
    fast::SqOptions o;
    o.tol = a.tol;
    o.upsampling = upsampling;
    o.threads = a.threads;
    o.memory_limit_gb = a.max_memory_gb;
    o.s_bound_guess = s_bound_guess;
    std::string folded_summary;
    auto evaluate = [&](const fast::SqOptions& opt, fast::SqReport& rep_out) {
      std::vector<double> values = fast::structure_factor(pts, low, opt, &rep_out);
      folded_summary.clear();
      if (a.fold > 1) {
        fast::SqReport rep_high;
        const std::vector<double> S_high = fast::structure_factor(pts, high, opt, &rep_high);
        for (const std::size_t i : above(high, low.q_max)) values.push_back(S_high[i]);
        folded_summary = "folded part: " + rep_high.summary();
        rep_out.seconds_sort += rep_high.seconds_sort;
        rep_out.seconds_spread += rep_high.seconds_spread;
        rep_out.seconds_fft += rep_high.seconds_fft;
        rep_out.seconds_deconvolve += rep_high.seconds_deconvolve;
        rep_out.predicted_error = std::max(rep_out.predicted_error, rep_high.predicted_error);
      }
      return values;
    };
    auto check = [&](const std::vector<double>& values) {
      if (a.check == 0) return compare::SqComparison{};  // no gate asked for: passes
      const compare::SqComparison c = compare::spot_check_sq(pts, set, values, a.tol, a.check);
      if (!c.passed())
        progress(fmt::format("spot check max |dS| = {:.3g} > tol; repeating with a larger image bound",
                             c.max_abs_error));
      return c;
    };
    const compare::CheckedSq result = compare::checked_structure_factor(o, evaluate, check);
    S = result.S;
    rep = result.report;
    attempts = result.attempts;
    t_check = result.seconds_check;
    prov.extra.push_back(rep.summary());
    if (!folded_summary.empty()) prov.extra.push_back(folded_summary);
    if (a.check > 0)
      prov.extra.push_back(fmt::format(
          "spot check against the direct sum on {} vectors: max |dS| = {:.3g} (tol {:.3g}){}",
          result.check.n_compared, result.check.max_abs_error, a.tol,
          attempts > 1 ? fmt::format(", after {} repeat(s) with a larger image bound", attempts - 1)
                       : ""));
  }
  const double t_compute = since(t_start) - t_compute_start - t_check;

  t0 = Clock::now();
  const std::vector<SqBin> bins = bin_by_q(set, S, dq);
  for (const double v : S)
    if (!std::isfinite(v))
      throw NumericalError("S(q) has a non-finite value; nothing written (please report the input)");
  // Every output is written to its temporary and renamed into place only when all are complete:
  // a failed plot leaves no CSV behind, and existing files are kept.
  io::TemporaryOutput csv(a.output);
  write_text_file(csv.temporary(), a.output, binned_sq_csv(bins, prov));
  std::unique_ptr<io::TemporaryOutput> per_vector, png;
  if (!a.per_vector.empty()) {
    per_vector = std::make_unique<io::TemporaryOutput>(a.per_vector);
    write_text_file(per_vector->temporary(), a.per_vector, per_vector_sq_csv(set, S, prov));
  }
  if (!a.plot.empty()) {
    png = std::make_unique<io::TemporaryOutput>(a.plot);
    plot_sq(csv.temporary(), png->temporary(), a.plot, a.output);
  }
  csv.commit();
  if (per_vector) per_vector->commit();
  if (png) png->commit();
  const double t_write = since(t0);

  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  fmt::print("jampack sq: N = {}, {} vectors (|q| <= {:.4g}), {} bins -> {}\n", pts.size(),
             2 * set.size(), q_max, bins.size(), a.output);
  if (a.method == "fast")
    fmt::print("  kernel w = {}, grid {}x{}x{}, predicted max |dS| <= {:.2g}\n", rep.kernel.width,
               rep.grid[0], rep.grid[1], rep.grid[2], rep.predicted_error);
  fmt::print("  time: read {:.3f} s, {} {:.3f} s{} (sort {:.3f}, spread {:.3f}, fft {:.3f}, "
             "deconvolve {:.3f}), spot check {:.3f} s, write/plot {:.3f} s, total {:.3f} s; peak "
             "memory {:.3f} GB\n",
             t_read, a.method, t_compute,
             attempts > 1 ? fmt::format(" in {} attempts, the last", attempts) : "",
             rep.seconds_sort, rep.seconds_spread, rep.seconds_fft, rep.seconds_deconvolve,
             t_check, t_write, since(t_start), ru.ru_maxrss * 1024e-9);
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
