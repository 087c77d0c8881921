// The run of a report (analysis/report.hpp): the folders checked before anything runs, each step
// as a process (fork + exec, its output to its log) in a working folder beside the report folder,
// then commands.sh and index.html, and the working folder renamed into place.
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis/report.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"
#include "core/io/text_reader.hpp"
#include "core/sq_fit.hpp"
#include "sim/stages.hpp"

namespace jampack::analysis {
namespace fs = std::filesystem;
namespace {

std::string absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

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

}  // namespace

std::string check_report_folders(const std::string& source, const std::string& output) {
  const std::string out = absolute(output.empty() ? (fs::path(source) / "report").string() : output);
  if (!fs::is_directory(source)) throw InputError(fmt::format("{}: not a folder (report DIR)", source));
  if (fs::exists(out) && !(fs::is_directory(out) && (fs::is_empty(out) || fs::exists(fs::path(out) / "index.html"))))
    throw OutputError(fmt::format("report folder {}: exists and is not an earlier report (no index.html); give another folder", out));
  if (!fs::is_directory(fs::path(out).parent_path()))
    throw OutputError(fmt::format("report folder {}: the folder {} does not exist", out, fs::path(out).parent_path().string()));
  if (::access(fs::path(out).parent_path().c_str(), W_OK | X_OK) != 0)
    throw OutputError(fmt::format("report folder {}: the folder {} is not writable ({})", out, fs::path(out).parent_path().string(),
                                  std::strerror(errno)));
  if (const fs::path thermo = fs::path(source) / "thermo.csv"; fs::is_regular_file(thermo))
    check_thermo_file(thermo.string());
  return out;
}

void check_report_baseline(const std::string& baseline) {
  if (!fs::is_regular_file(baseline)) throw InputError(fmt::format("{}: no such file", baseline));
  read_binned_sq(baseline);  // a binned S(q) CSV, or refused here rather than as a missing finding
}

ReportStepCounts run_report_steps(Report& r, const std::string& work, const std::string& out,
                                  const std::function<void(const std::string&)>& say) {
  std::error_code ec;
  fs::remove_all(work, ec);
  fs::create_directories(fs::path(work) / "logs", ec);
  for (const ReportPacking& k : r.packings)
    if (!ec) fs::create_directories(fs::path(work) / k.name, ec);
  if (ec) throw OutputError(fmt::format("report folder {}: cannot create the working folder {} ({})", out, work, ec.message()));
  // A signal (Ctrl-C) between steps: the working folder is removed and the report ends by it.
  io::install_deferred_signals();
  const auto stop_if_signalled = [&] {
    if (const int sig = io::deferred_signal()) {
      std::error_code ignored;
      fs::remove_all(work, ignored);
      io::end_by_signal(sig);
    }
  };
  ReportStepCounts c;
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    ReportStep& s = r.steps[i];
    const bool ready = std::all_of(s.needs.begin(), s.needs.end(), [&](std::size_t j) { return r.steps[j].status == 0; });
    if (!ready) {
      s.last_line = "not run: a step it needs did not succeed";
      continue;
    }
    say(fmt::format("[{}/{}] {}", i + 1, r.steps.size(), s.title));
    s.status = run_step(s, work);
    stop_if_signalled();
    s.last_line = last_line_of((fs::path(work) / s.log).string());
    if (s.status != 0) {
      (s.optional ? c.findings : c.failed) += 1;
      if (!s.optional && c.first_failure == 0) c.first_failure = s.status;
      say(fmt::format("  {} {}: {}", s.optional ? "not found" : "FAILED", s.status, s.last_line));
    }
  }
  stop_if_signalled();
  io::write_text_file((fs::path(work) / "commands.sh").string(), "commands.sh", report_commands_script(r));
  io::write_text_file((fs::path(work) / "index.html").string(), "index.html", report_index_html(r, work));
  return c;
}

void put_report_in_place(const std::string& work, const std::string& out) {
  std::error_code ec;
  const std::string previous = out + ".old-" + std::to_string(::getpid());
  if (fs::exists(out)) fs::rename(out, previous, ec);
  if (!ec) fs::rename(work, out, ec);
  if (ec) throw OutputError(fmt::format("report folder {}: cannot put the report in place ({}); it is in {}", out, ec.message(), work));
  fs::remove_all(previous, ec);
}

}  // namespace jampack::analysis
