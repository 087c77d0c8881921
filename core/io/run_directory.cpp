#include "core/io/run_directory.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "core/io/h5md_frames.hpp"
#include "core/io/output_files.hpp"

namespace jampack::io {

namespace fs = std::filesystem;

const std::vector<std::string>& run_file_names() {
  static const std::vector<std::string> names{"thermo.csv", "final.h5", "final.data", "checkpoint.h5",
                                              "snapshots.h5", "run.log"};
  return names;
}

std::vector<std::string> existing_run_files(const std::string& dir) {
  std::vector<std::string> present;
  std::error_code ec;
  for (const std::string& name : run_file_names())
    for (const std::string& file : {name, name + ".tmp"})
      if (fs::exists(fs::path(dir) / file, ec)) present.push_back(file);
  return present;
}

void refuse_occupied_directory(const std::string& dir, const std::vector<std::string>& present, const RunOptionNames& names) {
  if (present.empty()) return;
  throw OutputError(fmt::format(
      "{} {}: holds an earlier run ({}); a fresh run would mix its files with that run's. Choose "
      "another {} directory, continue that run with {} {}, or replace it with {} "
      "(its files are removed once the new run has passed its checks)",
      names.output, dir, fmt::join(present, ", "), names.output, names.restart, (fs::path(dir) / "checkpoint.h5").string(),
      names.overwrite));
}

void remove_run_files(const std::string& dir) {
  // The results first, the log last: a process killed part-way leaves what remains of the earlier
  // run looking like that run interrupted (its log, rows, checkpoint), never its final files
  // without them.
  std::vector<std::string> files = existing_run_files(dir);
  const std::vector<std::string> order{"final.h5", "final.data", "snapshots.h5", "checkpoint.h5", "thermo.csv", "run.log"};
  const auto rank = [&](const std::string& f) {
    const std::string base = f.size() > 4 && f.compare(f.size() - 4, 4, ".tmp") == 0 ? f.substr(0, f.size() - 4) : f;
    return std::find(order.begin(), order.end(), base) - order.begin();
  };
  std::stable_sort(files.begin(), files.end(), [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  for (const std::string& file : files) {
    const fs::path path = fs::path(dir) / file;
    std::error_code ec;
    fs::remove(path, ec);
    if (ec) throw OutputError(fmt::format("-o {}: cannot remove the earlier run's {} ({})", dir, file, ec.message()));
  }
}

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The checksum inside "# case: PATH (crc32:XXXXXXXX)".
std::string case_checksum_of_line(const std::string& line) {
  const std::size_t open = line.rfind("(crc32:");
  const std::size_t close = line.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return {};
  return line.substr(open + 1, close - open - 1);
}

}  // namespace

std::vector<DifferingLine> differing_lines(const std::string& then, const std::string& now) {
  const std::vector<std::string> a = lines_of(then), b = lines_of(now);
  std::vector<DifferingLine> out;
  for (std::size_t k = 0; k < std::max(a.size(), b.size()); ++k) {
    DifferingLine d{k + 1, std::nullopt, std::nullopt};
    if (k < a.size()) d.then = a[k];
    if (k < b.size()) d.now = b[k];
    if (d.then != d.now) out.push_back(std::move(d));
  }
  return out;
}

std::string case_difference(const std::string& then, const std::string& now, std::size_t limit) {
  const std::vector<DifferingLine> lines = differing_lines(then, now);
  std::vector<std::string> out;
  for (std::size_t k = 0; k < std::min(limit, lines.size()); ++k)
    out.push_back(fmt::format("line {}: {} in the checkpoint's case, {} now", lines[k].line,
                              lines[k].then ? "'" + *lines[k].then + "'" : "nothing",
                              lines[k].now ? "'" + *lines[k].now + "'" : "nothing"));
  if (lines.size() > limit) out.push_back(fmt::format("and {} more", lines.size() - limit));
  return fmt::format("{}", fmt::join(out, "; "));
}

std::string thermo_through(const std::string& path, int stage, std::int64_t step, const RunIdentity& id) {
  std::ifstream in(path);
  if (!in)
    throw InputError(fmt::format("{}: missing; --restart continues the thermo.csv of the run that wrote the "
                                 "checkpoint, in the same -o directory",
                                 path));
  std::string line, kept, checksum;
  bool header = false;
  std::int64_t rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      if (line.rfind("# case: ", 0) == 0 && checksum.empty()) checksum = case_checksum_of_line(line);
      kept += line + "\n";
      continue;
    }
    if (!header) {
      header = true;
      kept += line + "\n";
      continue;
    }
    int row_stage = 0;
    long long row_step = 0;
    if (std::sscanf(line.c_str(), "%d,%lld", &row_stage, &row_step) != 2) break;
    if (row_stage > stage || (row_stage == stage && row_step > step)) break;
    kept += line + "\n";
    ++rows;
  }
  if (checksum != id.case_checksum)
    throw InputError(fmt::format("{}: belongs to another run (its case checksum is {}, the checkpoint's {}); "
                                 "--restart continues the thermo.csv of the run that wrote the checkpoint",
                                 path, checksum.empty() ? "missing" : checksum, id.case_checksum));
  if (rows != id.thermo_rows)
    throw InputError(fmt::format("{}: holds {} rows up to stage {}, step {} where the run that wrote the "
                                 "checkpoint had written {}; it is {} and cannot be continued (start the run "
                                 "afresh with --overwrite, or restore the file)",
                                 path, rows, stage, step, id.thermo_rows,
                                 rows < id.thermo_rows ? "cut short" : "not that run's"));
  return kept;
}

void check_frames_through(const std::string& path, std::int64_t step, const RunIdentity& id) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    if (id.frames == 0) return;
    throw InputError(fmt::format("{}: missing; the run that wrote the checkpoint had written {} frames into it "
                                 "(restore the file, or start the run afresh with --overwrite)",
                                 path, id.frames));
  }
  const std::size_t frames = count_h5md_frames_through(path, step);
  if (static_cast<std::int64_t>(frames) != id.frames)
    throw InputError(fmt::format("{}: holds {} frames up to step {} where the run that wrote the checkpoint had "
                                 "written {}; it is not that run's (restore the file, or start afresh with "
                                 "--overwrite)",
                                 path, frames, step, id.frames));
}

}  // namespace jampack::io
