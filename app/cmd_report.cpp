// jampack report DIR [-o OUT]: S(q), the low-q fit, the prepeak, coordination at W = 8, 16, 32,
// g(r), thermo and trajectory plots of a folder of packings or of a `jampack run` output, as
// jampack commands and tools/*.py run one after another (app/report.hpp). The report is built in a
// temporary folder next to OUT and renamed into place when every step has run, so OUT is either
// the previous report or the new one.
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/output.hpp"
#include "app/report.hpp"
#include "core/io/output_files.hpp"
#include "sim/stages.hpp"
#include "core/sq_fit.hpp"
#include "core/io/snapshot_io.hpp"
#include "sim/kinetic.hpp"

namespace jampack::app {
namespace fs = std::filesystem;
namespace {

struct ReportArgs {
  std::string dir, output, windows = "8,16,32", fit_range = "1:4", prepeak_range = "0:1.5", baseline;
  int threads = 0;
};

std::string absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("report: cannot find the jampack executable (/proc/self/exe)");
  return p.string();
}

// Packing files of a folder: every regular file whose name jampack can read, in name order;
// the run state (checkpoint.h5) and the trajectory (snapshots.h5) of a run folder are not packings.
std::vector<std::string> packings_in(const std::string& dir, bool run_output, const std::string& skip) {
  std::vector<std::string> found;
  if (run_output) {
    for (const char* name : {"final.h5", "final.data"})
      if (fs::is_regular_file(fs::path(dir) / name)) return {absolute((fs::path(dir) / name).string())};
    throw InputError(fmt::format("{}: a jampack run folder (thermo.csv) without final.h5 or final.data: the run has not "
                                 "finished; report on it when it has", dir));
  }
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || absolute(e.path().string()) == skip) continue;
    const std::string name = e.path().filename().string();
    if (name == "checkpoint.h5" || name == "snapshots.h5" || name.ends_with(".tmp")) continue;
    try {
      io::format_from_path(name);
    } catch (const InputError&) {
      continue;
    }
    found.push_back(absolute(e.path().string()));
  }
  std::sort(found.begin(), found.end());
  if (found.empty())
    throw InputError(fmt::format("{}: no packing file (.data, .dump, .lammpstrj, .h5, .h5md, .xyz, .extxyz, optionally "
                                 ".gz) and no jampack run output (thermo.csv)", dir));
  return found;
}

// The subfolder name of a packing: its file name without the extensions jampack reads.
std::string packing_name(const std::string& path, std::vector<std::string>& taken) {
  std::string name = fs::path(path).filename().string();
  if (name.ends_with(".gz")) name.resize(name.size() - 3);
  name = fs::path(name).stem().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  std::string unique = name;
  for (int k = 2; std::find(taken.begin(), taken.end(), unique) != taken.end(); ++k) unique = fmt::format("{}_{}", name, k);
  taken.push_back(unique);
  return unique;
}

std::string number(double v) { return fmt::format("{:.6g}", v); }

// What the report needs to know of a packing before it runs anything on it.
ReportPacking describe(const std::string& path, const std::string& name, const std::vector<double>& W,
                       const ReportArgs& a) {
  ReportPacking k;
  k.name = name;
  k.input = path;
  io::ReadOptions ro;
  const Snapshot s = io::read_snapshot(path, ro);
  const Particles& p = s.particles;
  k.n = p.size();
  if (k.n < 2) throw InputError(fmt::format("{}: {} particle(s); a report needs a packing", path, k.n));
  k.periodic = s.periodic[0] && s.periodic[1] && s.periodic[2];
  k.bed = s.periodic[0] && s.periodic[1] && !s.periodic[2] && s.box.xz() == 0 && s.box.yz() == 0;
  const Eigen::Vector3d widths = s.box.perpendicular_widths();
  k.min_width = k.bed ? std::min(widths(0), widths(1)) : widths.minCoeff();
  double z_lo = p.position[2], z_hi = p.position[2];
  for (std::size_t i = 0; i < k.n; ++i) {
    z_lo = std::min(z_lo, p.position[3 * i + 2]);
    z_hi = std::max(z_hi, p.position[3 * i + 2]);
  }
  k.z_mid = 0.5 * (z_lo + z_hi);
  if (p.has_radius()) {
    for (double r : p.radius) k.sigma += 2 * r;
    k.sigma /= static_cast<double>(k.n);
    k.phi = sim::packing_fraction(p, s.box);
  } else {
    k.sigma = 1;
    k.note += "no radii in the file: sigma = 1 length unit, phi unknown; ";
  }
  for (double w : W)
    (0.5 * w * k.sigma < 0.5 * k.min_width && (k.periodic || k.bed) ? k.windows : k.windows_dropped).push_back(w);
  const auto [f0, f1] = parse_range(a.fit_range, "--fit-range", "QMIN:QMAX");
  const auto [p0, p1] = parse_range(a.prepeak_range, "--prepeak-range", "QMIN:QMAX");
  k.fit_min = f0 / k.sigma;
  k.fit_max = f1 / k.sigma;
  k.prepeak_min = p0 / k.sigma;
  k.prepeak_max = p1 / k.sigma;
  return k;
}

std::string joined(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + fmt::format("{:g}", x);
  return s;
}

// Adds the commands of one packing to the report.
void plan_packing(Report& r, ReportPacking& k, const std::string& jampack, const ReportArgs& a) {
  const std::string py = "/usr/bin/python3", tools = JAMPACK_TOOLS_DIR;
  const std::string d = k.name + "/";
  auto add = [&](ReportStep s) {
    r.steps.push_back(std::move(s));
    return static_cast<long>(r.steps.size() - 1);
  };
  auto log = [&](const std::string& what) { return "logs/" + k.name + "." + what + ".log"; };
  std::vector<std::string> threads;
  if (a.threads > 0) threads = {"--threads", std::to_string(a.threads)};
  auto with_threads = [&](std::vector<std::string> v) {
    v.insert(v.end(), threads.begin(), threads.end());
    return v;
  };
  const std::string range_fit = number(k.fit_min) + ":" + number(k.fit_max);
  const std::string range_prepeak = number(k.prepeak_min) + ":" + number(k.prepeak_max);

  std::vector<std::string> sq = {jampack, "sq", k.input, "-o", d + "sq.csv"};
  if (!k.periodic) {
    sq.push_back("--2d");
    k.note += k.bed ? fmt::format("open in z (a bed): S(q) in 2D with q_z = 0; coordination in the slab {:.4g} <= z < "
                                  "{:.4g} (the middle 4 sigma, normalised by its phi); g(r) needs a periodic box; ",
                                  k.z_mid - 2 * k.sigma, k.z_mid + 2 * k.sigma)
                    : "not periodic in x or y: S(q) in 2D with q_z = 0 only; ";
  }
  k.sq = add({"S(q)", with_threads(sq), log("sq"), {d + "sq.csv"}, false, {}});
  k.fit = add({"fit S = A + B q", {jampack, "fit", d + "sq.csv", "--q-range", range_fit, "-o", d + "fit.json"}, log("fit"),
               {d + "fit.json"}, false, {static_cast<std::size_t>(k.sq)}});
  std::vector<std::string> prepeak = {jampack, "prepeak", d + "sq.csv", "--q-range", range_prepeak, "-o", d + "prepeak.json"};
  std::vector<std::size_t> prepeak_needs = {static_cast<std::size_t>(k.sq)};
  if (a.baseline.empty()) {
    prepeak.insert(prepeak.end(), {"--fit", d + "fit.json"});
    prepeak_needs.push_back(static_cast<std::size_t>(k.fit));
  } else {
    prepeak.insert(prepeak.end(), {"--baseline", absolute(a.baseline)});
  }
  k.prepeak = add({"prepeak", prepeak, log("prepeak"), {d + "prepeak.json"}, true, prepeak_needs});

  const std::string pi2 = number(2 * std::numbers::pi / k.sigma);
  const auto sq_plot = [&](const std::string& png, std::vector<std::string> extra) {
    std::vector<std::string> v = {py, tools + "/plot_sq.py", d + "sq.csv", "-o", d + png, "--label", k.name,
                                  "--fit", d + "fit.json"};
    v.insert(v.end(), extra.begin(), extra.end());
    return v;
  };
  const long full = add({"S(q) figure", sq_plot("sq.png", {}), log("plot_sq"), {d + "sq.png"}, false,
                         {static_cast<std::size_t>(k.sq), static_cast<std::size_t>(k.fit)}});
  k.figures.push_back({"S(q) with the fit line", d + "sq.png"});
  // The low-q figure marks the prepeak when one was found (a second figure step, so that a packing
  // without prepeak still gets its low-q plot).
  add({"S(q) low-q figure", sq_plot("sq_lowq.png", {"--logx", "--logy", "--qmax", pi2}), log("plot_sq_lowq"),
       {d + "sq_lowq.png"}, false, {static_cast<std::size_t>(full)}});
  k.figures.push_back({"S(q) for q sigma < 2 pi, log axes", d + "sq_lowq.png"});
  add({"S(q) prepeak figure", sq_plot("sq_prepeak.png", {"--qmax", pi2, "--prepeak", d + "prepeak.json"}),
       log("plot_sq_prepeak"), {d + "sq_prepeak.png"}, true, {static_cast<std::size_t>(full), static_cast<std::size_t>(k.prepeak)}});
  k.figures.push_back({"S(q) for q sigma < 2 pi with the prepeak (if found)", d + "sq_prepeak.png"});

  if ((k.periodic || k.bed) && !k.windows.empty()) {
    std::vector<std::string> coord = {jampack, "coord", k.input, "--W", joined(k.windows), "-o", d + "coord.csv"};
    if (k.bed) coord.insert(coord.end(), {"--slab", number(k.z_mid - 2 * k.sigma) + ":" + number(k.z_mid + 2 * k.sigma)});
    k.coord = add({"coordination", with_threads(coord), log("coord"), {d + "coord.csv"}, false, {}});
    for (double w : k.windows) {
      const std::string png = fmt::format("{}coord_W{:g}.png", d, w);
      std::vector<std::string> plot = {py, tools + "/plot_coord.py", d + "coord.csv", "--W", fmt::format("{:g}", w),
                                       "--thickness", number(4 * k.sigma), "-o", png};
      // A bed's slab lies in the middle of its centres, not of its box (whose top is the pour's last layer).
      if (k.bed) plot.insert(plot.end(), {"--center", number(k.z_mid)});
      add({fmt::format("coordination slice W = {:g}", w), plot,
           log(fmt::format("plot_coord_W{:g}", w)), {png}, false, {static_cast<std::size_t>(k.coord)}});
      k.figures.push_back({fmt::format("c(W = {:g}) in a slab 4 sigma thick, +-1 %", w), png});
    }
  }
  if (!k.windows_dropped.empty() && (k.periodic || k.bed))
    k.note += fmt::format("W = {} left out: W sigma / 2 reaches half the smallest box width {:.4g}; ",
                          joined(k.windows_dropped), k.min_width);
  if (k.periodic) {
    k.rdf = add({"g(r)", with_threads({jampack, "rdf", k.input, "-o", d + "rdf.csv"}), log("rdf"), {d + "rdf.csv"}, false, {}});
    add({"g(r) figure", {py, tools + "/plot_rdf.py", d + "rdf.csv", "-o", d + "rdf.png", "--label", k.name}, log("plot_rdf"),
         {d + "rdf.png"}, false, {static_cast<std::size_t>(k.rdf)}});
    k.figures.push_back({"g(r)", d + "rdf.png"});
  }
}

// A run folder's thermo.csv must be one `jampack run` wrote (its header after # lines, rows of
// numbers), else the report refuses it up front (InputError naming the file and line) rather than
// as a failed figure.
void check_thermo_file(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  long line_no = 0;
  bool header = false;
  int expected_columns = 22;  // 23 with a shear stage's strain, 24 with a pour's columns
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line == sim::thermo_header(true)) expected_columns = 23;
      else if (line == sim::thermo_header(false, true)) expected_columns = 24;
      else if (line != sim::thermo_header())
        throw InputError(fmt::format("{}: line {}: expected the header of a jampack run's thermo.csv ({}...), found '{}'",
                                     path, line_no, sim::thermo_header().substr(0, 40), line.substr(0, 60)));
      header = true;
      continue;
    }
    std::stringstream fields(line);
    int columns = 0;
    for (std::string c; std::getline(fields, c, ',');) {
      double v = 0;
      if (!io::parse_double(c, v))
        throw InputError(fmt::format("{}: line {}: column {} '{}' is not a number", path, line_no, columns + 1, c));
      ++columns;
    }
    if (columns != expected_columns)
      throw InputError(fmt::format("{}: line {}: expected {} columns, found {}", path, line_no, expected_columns, columns));
  }
  if (!header) throw InputError(fmt::format("{}: no thermo.csv header: not a jampack run's thermo.csv", path));
}

// Runs one step in `folder` (fork + exec, its output to its log); the exit status.
int run_step(const ReportStep& s, const std::string& folder) {
  std::fflush(nullptr);
  const pid_t child = ::fork();
  if (child < 0) throw ResourceError("report: cannot start a process (fork failed)");
  if (child == 0) {
    if (::chdir(folder.c_str()) != 0) ::_exit(127);
    const int fd = ::open(s.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) ::_exit(127);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (const std::string& x : s.argv) argv.push_back(const_cast<char*>(x.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The line of a log that says how the step ended: the last one a jampack command starts with
// "jampack" (its summary or its error), else the last line.
std::string last_line_of(const std::string& path) {
  std::ifstream in(path);
  std::string line, last, summary;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("jampack", 0) == 0) summary = line;
  }
  return summary.empty() ? last : summary;
}

// The folder reported on and the report's folder, checked before any step: returns OUT (absolute).
std::string checked_report_folders(const ReportArgs& a) {
  const std::string out = absolute(a.output.empty() ? (fs::path(a.dir) / "report").string() : a.output);
  if (!fs::is_directory(a.dir)) throw InputError(fmt::format("{}: not a folder (report DIR)", a.dir));
  if (fs::exists(out) && !(fs::is_directory(out) && (fs::is_empty(out) || fs::exists(fs::path(out) / "index.html"))))
    throw OutputError(fmt::format("-o {}: exists and is not an earlier report (no index.html); give another folder", out));
  if (!fs::is_directory(fs::path(out).parent_path()))
    throw OutputError(fmt::format("-o {}: the folder {} does not exist", out, fs::path(out).parent_path().string()));
  if (::access(fs::path(out).parent_path().c_str(), W_OK | X_OK) != 0)
    throw OutputError(fmt::format("-o {}: the folder {} is not writable ({})", out, fs::path(out).parent_path().string(),
                                  std::strerror(errno)));
  if (!a.baseline.empty() && !fs::is_regular_file(a.baseline))
    throw InputError(fmt::format("--baseline {}: no such file", a.baseline));
  if (!a.baseline.empty()) {  // a binned S(q) CSV, or refused here rather than as a missing finding
    try {
      read_binned_sq(a.baseline);
    } catch (const InputError& e) {
      throw InputError(fmt::format("--baseline: {}", e.what()));
    }
  }
  if (const fs::path thermo = fs::path(a.dir) / "thermo.csv"; fs::is_regular_file(thermo))
    check_thermo_file(thermo.string());
  return out;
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

// With more than one packing: S(q) (full and low q) and g(r) of all of them on one figure each.
void plan_overlays(Report& r) {
  const std::string py = "/usr/bin/python3", tools = JAMPACK_TOOLS_DIR;
  if (r.packings.size() <= 1) return;
  std::vector<std::string> overlay = {py, tools + "/plot_sq.py"}, labels, rdfs = {py, tools + "/plot_rdf.py"}, rdf_labels;
  std::vector<std::size_t> needs, rdf_needs;
  for (const ReportPacking& k : r.packings) {
    overlay.push_back(k.name + "/sq.csv");
    labels.insert(labels.end(), {"--label", k.name});
    needs.push_back(static_cast<std::size_t>(k.sq));
    if (k.rdf >= 0) {
      rdfs.push_back(k.name + "/rdf.csv");
      rdf_labels.insert(rdf_labels.end(), {"--label", k.name});
      rdf_needs.push_back(static_cast<std::size_t>(k.rdf));
    }
  }
  std::vector<std::string> full = overlay, low = overlay;
  full.insert(full.end(), {"-o", "sq_all.png"});
  full.insert(full.end(), labels.begin(), labels.end());
  low.insert(low.end(), {"-o", "sq_all_lowq.png", "--logx", "--logy", "--qmax", number(2 * std::numbers::pi / r.packings[0].sigma)});
  low.insert(low.end(), labels.begin(), labels.end());
  r.steps.push_back({"S(q) of every packing", full, "logs/sq_all.log", {"sq_all.png"}, false, needs});
  r.figures.push_back({"S(q) of every packing", "sq_all.png"});
  r.steps.push_back({"S(q) of every packing, low q", low, "logs/sq_all_lowq.log", {"sq_all_lowq.png"}, false, needs});
  r.figures.push_back({"S(q) of every packing, q sigma < 2 pi, log axes", "sq_all_lowq.png"});
  if (rdf_needs.size() > 1) {
    rdfs.insert(rdfs.end(), {"-o", "rdf_all.png"});
    rdfs.insert(rdfs.end(), rdf_labels.begin(), rdf_labels.end());
    r.steps.push_back({"g(r) of every packing", rdfs, "logs/rdf_all.log", {"rdf_all.png"}, false, rdf_needs});
    r.figures.push_back({"g(r) of every packing", "rdf_all.png"});
  }
}

// A `jampack run` folder: the thermo figure, and S(q) of every snapshot beside the final packing's.
void plan_run_output(Report& r, const std::string& jampack, const ReportArgs& a) {
  if (!r.run_output) return;
  const std::string py = "/usr/bin/python3", tools = JAMPACK_TOOLS_DIR, source = r.source;
  r.steps.push_back({"thermo figure", {py, tools + "/plot_thermo.py", source + "/thermo.csv", "-o", "thermo.png"},
                     "logs/thermo.log", {"thermo.png"}, false, {}});
  r.figures.push_back({"phi, P, KE per particle and Z against the step", "thermo.png"});
  const std::string snapshots = source + "/snapshots.h5";
  if (fs::is_regular_file(snapshots)) {
    std::vector<std::string> sq = {jampack, "sq", snapshots, "--frame", "all", "-o", "sq_snapshots.csv"};
    if (!r.packings[0].periodic) sq.push_back("--2d");
    if (a.threads > 0) sq.insert(sq.end(), {"--threads", std::to_string(a.threads)});
    r.steps.push_back({"S(q) of every snapshot", sq, "logs/sq_snapshots.log", {"sq_snapshots.csv"}, false, {}});
    const std::size_t frames = r.steps.size() - 1;
    r.trajectory_table = "sq_snapshots.csv";
    r.steps.push_back({"S(q) of every snapshot, figure",
                       {py, tools + "/plot_sq.py", "sq_snapshots.csv", r.packings[0].name + "/sq.csv", "--label", "snapshot",
                        "--label", "final", "--logx", "--logy", "--qmax",
                        number(2 * std::numbers::pi / r.packings[0].sigma), "-o", "sq_snapshots.png"},
                       "logs/sq_snapshots_plot.log", {"sq_snapshots.png"}, false,
                       {frames, static_cast<std::size_t>(r.packings[0].sq)}});
    r.figures.push_back({"S(q) of the snapshots and of the final packing, low q", "sq_snapshots.png"});
  }
}

struct StepCounts {
  std::size_t failed = 0, findings = 0;
  int first_failure = 0;  // exit status of the first failed step (0: none)
};

// Runs every step whose inputs exist in the working folder `work`, then writes commands.sh and
// index.html there. A signal between steps removes the folder and ends the report by it.
StepCounts run_steps(Report& r, const std::string& work, const std::string& out) {
  std::error_code ec;
  fs::remove_all(work, ec);
  fs::create_directories(fs::path(work) / "logs", ec);
  for (const ReportPacking& k : r.packings)
    if (!ec) fs::create_directories(fs::path(work) / k.name, ec);
  if (ec) throw OutputError(fmt::format("-o {}: cannot create the working folder {} ({})", out, work, ec.message()));
  // A signal (Ctrl-C) between steps: the working folder is removed and the report ends by it.
  io::install_deferred_signals();
  const auto stop_if_signalled = [&] {
    if (const int sig = io::deferred_signal()) {
      std::error_code ignored;
      fs::remove_all(work, ignored);
      io::end_by_signal(sig);
    }
  };
  StepCounts c;
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    ReportStep& s = r.steps[i];
    const bool ready = std::all_of(s.needs.begin(), s.needs.end(), [&](std::size_t j) { return r.steps[j].status == 0; });
    if (!ready) {
      s.last_line = "not run: a step it needs did not succeed";
      continue;
    }
    fmt::print("jampack report: [{}/{}] {}\n", i + 1, r.steps.size(), s.title);
    s.status = run_step(s, work);
    stop_if_signalled();
    s.last_line = last_line_of((fs::path(work) / s.log).string());
    if (s.status != 0) {
      (s.optional ? c.findings : c.failed) += 1;
      if (!s.optional && c.first_failure == 0) c.first_failure = s.status;
      fmt::print("jampack report:   {} {}: {}\n", s.optional ? "not found" : "FAILED", s.status, s.last_line);
    }
  }
  stop_if_signalled();
  write_text_file((fs::path(work) / "commands.sh").string(), "commands.sh", report_commands_script(r));
  write_text_file((fs::path(work) / "index.html").string(), "index.html", report_index_html(r, work));
  return c;
}

// Puts the finished working folder in place of OUT (an earlier report is replaced).
void put_in_place(const std::string& work, const std::string& out) {
  std::error_code ec;
  const std::string previous = out + ".old-" + std::to_string(::getpid());
  if (fs::exists(out)) fs::rename(out, previous, ec);
  if (!ec) fs::rename(work, out, ec);
  if (ec) throw OutputError(fmt::format("-o {}: cannot put the report in place ({}); it is in {}", out, ec.message(), work));
  fs::remove_all(previous, ec);
}

// The report ends with the status of its first failed step (app/exit_codes.hpp).
[[noreturn]] void throw_first_failure(const std::string& out, const StepCounts& c) {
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

void run_report(const ReportArgs& a, const Provenance& prov) {
  const std::string out = checked_report_folders(a);
  const std::vector<double> W = report_windows(a);
  Report r;
  r.source = absolute(a.dir);
  r.command_line = prov.command_line;
  r.run_output = fs::is_regular_file(fs::path(r.source) / "thermo.csv");
  const std::string jampack = self_executable();
  std::vector<std::string> taken = {"logs"};
  for (const std::string& path : packings_in(r.source, r.run_output, out)) {
    ReportPacking k = describe(path, packing_name(path, taken), W, a);
    fmt::print("jampack report: {} (N = {}, sigma = {:.6g}, phi = {:.6g})\n", k.name, k.n, k.sigma, k.phi);
    r.packings.push_back(std::move(k));
  }
  for (ReportPacking& k : r.packings) plan_packing(r, k, jampack, a);
  plan_overlays(r);
  plan_run_output(r, jampack, a);
  // Built in a fresh temporary folder beside OUT, renamed into place at the end.
  const std::string work = fmt::format("{}.tmp-{}", out, ::getpid());
  const StepCounts c = run_steps(r, work, out);
  put_in_place(work, out);
  fmt::print("jampack report: {} packing{}, {} steps ({} failed, {} without a finding) -> {}/index.html\n", r.packings.size(),
             r.packings.size() == 1 ? "" : "s", r.steps.size(), c.failed, c.findings, out);
  if (c.failed > 0) throw_first_failure(out, c);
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
  c->callback([args, provenance] { run_report(*args, provenance); });
}

}  // namespace jampack::app
