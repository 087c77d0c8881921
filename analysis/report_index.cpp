// index.html and commands.sh of jampack report (analysis/report.hpp): the numbers are read back from
// the files the steps wrote (fit.json, prepeak.json with nlohmann::json; the # summary lines of
// coord.csv; the tables of sq.csv and rdf.csv), never recomputed here.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "analysis/report.hpp"

namespace jampack::analysis {
namespace fs = std::filesystem;
namespace {

std::string html(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string shell_quoted(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=./:,") ==
                        std::string::npos)
    return s;
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string command_text(const ReportStep& s) {
  std::string t;
  for (const std::string& a : s.argv) t += (t.empty() ? "" : " ") + shell_quoted(a);
  return t;
}

bool succeeded(const Report& r, long step) { return step >= 0 && r.steps[static_cast<std::size_t>(step)].status == 0; }

// "v +- e" with e to two significant digits.
std::string pm(const nlohmann::json& j, const char* key) {
  const std::string err = std::string(key) + "_err";
  if (!j.contains(key) || !j[key].is_number()) return "-";
  if (!j.contains(err) || !j[err].is_number()) return fmt::format("{:.5g}", j[key].get<double>());
  return fmt::format("{:.5g} &plusmn; {:.2g}", j[key].get<double>(), j[err].get<double>());
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in, nullptr, false);  // discarded on error: the cells say "-"
}

// Rows of a CSV table below its # lines: the value of `column` and of `by` in each row.
std::vector<std::pair<double, double>> read_columns(const fs::path& p, const std::string& by, const std::string& column) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::pair<double, double>> rows;
  long ib = -1, ic = -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (header.empty()) {
      header = cells;
      for (std::size_t k = 0; k < header.size(); ++k) {
        if (header[k] == by) ib = static_cast<long>(k);
        if (header[k] == column) ic = static_cast<long>(k);
      }
      if (ib < 0 || ic < 0) return {};
      continue;
    }
    if (static_cast<long>(cells.size()) <= std::max(ib, ic)) continue;
    rows.push_back({std::strtod(cells[ib].c_str(), nullptr), std::strtod(cells[ic].c_str(), nullptr)});
  }
  return rows;
}

// "S_max at q" of a table: the row with the largest value.
std::string maximum_of(const fs::path& p, const std::string& by, const std::string& column) {
  const auto rows = read_columns(p, by, column);
  if (rows.empty()) return "-";
  auto best = rows.front();
  for (const auto& r : rows)
    if (r.second > best.second) best = r;
  return fmt::format("{:.4g} at {:.4g}", best.second, best.first);
}

struct CoordSummary {
  std::string W, mean, sd, outside;
};
std::vector<CoordSummary> coord_summaries(const fs::path& p) {
  static const std::regex line_re(R"(^# W = ([^:]+): mean c ([^,]+), standard deviation ([^,]+), fraction outside 1 \+- 0\.01: (\S+))");
  std::ifstream in(p);
  std::string line;
  std::vector<CoordSummary> out;
  std::smatch m;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '#') break;
    if (std::regex_search(line, m, line_re)) out.push_back({m[1], m[2], m[3], m[4]});
  }
  return out;
}

std::string link(const std::string& path) { return fmt::format("<a href=\"{0}\">{0}</a>", html(path)); }

}  // namespace

std::string report_commands_script(const Report& r) {
  std::string s = "#!/usr/bin/env bash\n# The commands of this report, in order (" + r.command_line +
                  "). Run from anywhere: they work in this folder.\nset -u\ncd \"$(dirname \"$0\")\"\n";
  for (const ReportStep& step : r.steps) s += "# " + step.title + "\n" + command_text(step) + " > " + step.log + " 2>&1\n";
  return s;
}

std::string report_index_html(const Report& r, const std::string& folder) {
  const fs::path dir(folder);
  std::string h = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>jampack report: " + html(r.source) +
                  "</title>\n<style>body{font-family:sans-serif;max-width:1200px;margin:1em auto}"
                  "table{border-collapse:collapse;font-size:85%}td,th{border:1px solid #bbb;padding:2px 6px}"
                  "th{background:#eee}img{max-width:560px;margin:4px}figure{display:inline-block;margin:4px}"
                  "figcaption{font-size:85%}.fail{color:#b00}.none{color:#777}code{font-size:85%}</style></head><body>\n";
  h += "<h1>jampack report</h1>\n<p>Source: <code>" + html(r.source) + "</code>" +
       (r.run_output ? " (a jampack run output)" : " (a folder of packings)") + "<br>Made by <code>" + html(r.command_line) +
       "</code> (jampack " JAMPACK_VERSION "). Every number below was written by one of the commands listed at the end "
       "(<a href=\"commands.sh\">commands.sh</a> runs them again).</p>\n";

  // The numbers.
  h += "<h2>Numbers</h2>\n<table><tr><th>packing</th><th>N</th><th>&sigma;</th><th>&phi;</th><th>S max at q</th>"
       "<th>fit q range</th><th>A</th><th>B</th><th>&chi;&sup2;/dof</th><th>prepeak q</th><th>height</th><th>FWHM</th>"
       "<th>excess</th><th>g max at r</th><th>c(W): W, mean, std, fraction outside &plusmn;1 %</th></tr>\n";
  for (const ReportPacking& k : r.packings) {
    const fs::path d = dir / k.name;
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{:.6g}</td><td>{}</td>", html(k.name), k.n, k.sigma,
                     k.phi > 0 ? fmt::format("{:.5f}", k.phi) : std::string("-"));
    h += "<td>" + (succeeded(r, k.sq) ? maximum_of(d / "sq.csv", "q_mean", "S_mean") : std::string("-")) + "</td>";
    h += fmt::format("<td>{:.4g} &ndash; {:.4g}</td>", k.fit_min, k.fit_max);
    if (succeeded(r, k.fit)) {
      const nlohmann::json f = read_json(d / "fit.json");
      h += "<td>" + pm(f, "A") + "</td><td>" + pm(f, "B") + "</td><td>" +
           (f.contains("chi2_dof") && f["chi2_dof"].is_number() ? fmt::format("{:.3g}", f["chi2_dof"].get<double>()) : "-") +
           "</td>";
    } else {
      h += "<td colspan=3 class=\"fail\">no fit</td>";
    }
    if (succeeded(r, k.prepeak)) {
      const nlohmann::json p = read_json(d / "prepeak.json");
      h += "<td>" + pm(p, "q_peak") + "</td><td>" + pm(p, "height") + "</td><td>" + pm(p, "fwhm") + "</td><td>" +
           pm(p, "excess") + "</td>";
    } else {
      const std::string why = k.prepeak >= 0 ? r.steps[static_cast<std::size_t>(k.prepeak)].last_line : "";
      h += fmt::format("<td colspan=4 class=\"none\">none in q = {:.4g} &ndash; {:.4g}: {}</td>", k.prepeak_min,
                       k.prepeak_max, html(why));
    }
    h += "<td>" + (succeeded(r, k.rdf) ? maximum_of(d / "rdf.csv", "r", "g") : std::string("-")) + "</td><td>";
    if (succeeded(r, k.coord))
      for (const CoordSummary& c : coord_summaries(d / "coord.csv"))
        h += fmt::format("W = {}: {}, {}, {}<br>", html(c.W), html(c.mean), html(c.sd), html(c.outside));
    else
      h += "-";
    h += "</td></tr>\n";
  }
  h += "</table>\n";
  for (const ReportPacking& k : r.packings)
    if (!k.note.empty()) h += "<p><b>" + html(k.name) + "</b>: " + html(k.note) + "</p>\n";
  h += "<p>Fit: weighted least squares S = A + B q over the bins in the q range (jampack fit). Prepeak: the largest "
       "excess of S(q) over the baseline in the prepeak range (jampack prepeak); &ldquo;none&rdquo; is its refusal "
       "(no excess, or a bump cut by the range). c(W) = n(W) / (&phi; W&sup3;) over the rows (jampack coord).</p>\n";

  // The figures.
  auto figure = [&](const std::string& caption, const std::string& png) {
    if (!fs::exists(dir / png)) return std::string();
    return fmt::format("<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\"></a><figcaption>{1}</figcaption></figure>\n",
                       html(png), html(caption));
  };
  h += "<h2>Figures</h2>\n";
  for (const auto& [caption, png] : r.figures) h += figure(caption, png);
  for (const ReportPacking& k : r.packings) {
    h += "<h3>" + html(k.name) + "</h3>\n<p><code>" + html(k.input) + "</code></p>\n";
    for (const auto& [caption, png] : k.figures) h += figure(caption, png);
  }
  if (!r.trajectory_table.empty() && fs::exists(dir / r.trajectory_table))
    h += "<p>S(q) of every snapshot: " + link(r.trajectory_table) + "</p>\n";

  // The commands.
  h += "<h2>Commands</h2>\n<table><tr><th>#</th><th>step</th><th>exit</th><th>command</th><th>files</th>"
       "<th>last line of its log</th></tr>\n";
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const ReportStep& s = r.steps[i];
    const std::string status = s.status < 0 ? "not run" : std::to_string(s.status);
    const char* cls = s.status == 0 ? "" : (s.optional ? " class=\"none\"" : " class=\"fail\"");
    std::string files;
    for (const std::string& p : s.products)
      if (fs::exists(dir / p)) files += link(p) + "<br>";
    files += link(s.log);
    h += fmt::format("<tr{}><td>{}</td><td>{}</td><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td></tr>\n", cls,
                     i + 1, html(s.title), status, html(command_text(s)), files, html(s.last_line));
  }
  h += "</table>\n</body></html>\n";
  return h;
}

}  // namespace jampack::analysis
