// The plan of a report (analysis/report.hpp): each packing read once (N, sigma, phi, the box's
// kind, the windows that fit it), then its commands -- S(q), the fit S = A + B q, the prepeak,
// coordination and g(r) with their figures -- and, for several packings or a run folder, the
// overlays, the thermo figure and S(q) of every snapshot. Nothing is run here.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <numbers>

#include "analysis/report.hpp"
#include "core/errors.hpp"
#include "core/io/snapshot_io.hpp"
#include "sim/kinetic.hpp"

namespace jampack::analysis {
namespace fs = std::filesystem;
namespace {

std::string absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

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
                       const ReportSettings& a) {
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
  const auto [f0, f1] = a.fit_range;
  const auto [p0, p1] = a.prepeak_range;
  k.fit_min = f0 / k.sigma;
  k.fit_max = f1 / k.sigma;
  k.prepeak_min = p0 / k.sigma;
  k.prepeak_max = p1 / k.sigma;
  return k;
}

std::string joined(const std::vector<double>& v) {
  std::string s;
  for (double x : v) {
    if (!s.empty()) s += ',';
    s += fmt::format("{:g}", x);
  }
  return s;
}

// Adds the commands of one packing to the report.
void plan_packing(Report& r, ReportPacking& k, const ReportSettings& a) {
  const std::string &jampack = a.jampack, &py = a.python, &tools = a.tools;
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

// With more than one packing: S(q) (full and low q) and g(r) of all of them on one figure each.
void plan_overlays(Report& r, const ReportSettings& a) {
  const std::string &py = a.python, &tools = a.tools;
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
void plan_run_output(Report& r, const ReportSettings& a) {
  if (!r.run_output) return;
  const std::string &jampack = a.jampack, &py = a.python, &tools = a.tools, &source = r.source;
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

}  // namespace

Report plan_report(const ReportSettings& settings) {
  Report r;
  r.source = absolute(settings.source);
  r.command_line = settings.command_line;
  r.run_output = fs::is_regular_file(fs::path(r.source) / "thermo.csv");
  std::vector<std::string> taken = {"logs"};
  for (const std::string& path : packings_in(r.source, r.run_output, settings.output))
    r.packings.push_back(describe(path, packing_name(path, taken), settings.windows, settings));
  for (ReportPacking& k : r.packings) plan_packing(r, k, settings);
  plan_overlays(r, settings);
  plan_run_output(r, settings);
  return r;
}

}  // namespace jampack::analysis
