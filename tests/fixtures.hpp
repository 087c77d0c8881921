// What the test suites share: a scratch directory, whole-file reads and writes, and running the
// jampack binary or a shell command with its exit status and output.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <cstdint>
#include <fstream>
#include <map>
#include <stdexcept>
#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

namespace jampack::testing {

namespace fs = std::filesystem;

// A fresh directory under the system's temporary directory, removed with everything in it at the
// end of the test.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& prefix = "jampack_test") {
    static int counter = 0;
    path = fs::temp_directory_path() / fmt::format("{}_{}_{}", prefix, ::getpid(), counter++);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path / name).string(); }
  std::string operator/(const std::string& name) const { return file(name); }
};

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_bytes(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

struct CommandResult {
  int status = -1;     // exit status; -1 if the process did not exit normally
  int signal = 0;      // the signal that ended it, if one did
  std::string output;  // stdout and stderr together
};

// Runs a shell command line, stdout and stderr captured together.
inline CommandResult run_shell(const std::string& command) {
  CommandResult r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int st = pclose(p);
  if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
  // A shell reports a child killed by a signal as 128 + its number.
  if (r.status > 128 && r.status < 160) r.signal = r.status - 128;
  return r;
}

// Runs a shell command; returns its exit status (-1 if it did not exit normally) and puts its
// stdout (and, with `with_stderr`, its stderr) in `output`.
inline int run_command(const std::string& command, std::string* output = nullptr,
                       bool with_stderr = true) {
  const fs::path out = fs::temp_directory_path() / fmt::format("jampack_test_run_{}", ::getpid());
  const int status = std::system(
      fmt::format("{} > '{}' {}", command, out.string(), with_stderr ? "2>&1" : "2>/dev/null").c_str());
  if (output) *output = read_bytes(out.string());
  std::error_code ignored;
  fs::remove(out, ignored);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The message of the `Error` that `f()` throws, failing the test if it throws none (another
// exception type escapes and fails the test case).
template <typename Error, typename F>
std::string error_message(F f) {
  try {
    f();
  } catch (const Error& e) {
    BOOST_TEST_MESSAGE("expected error: " << e.what());
    return e.what();
  }
  BOOST_FAIL("expected an exception, none was thrown");
  return {};
}

#ifdef JAMPACK_BINARY
// Runs `jampack ARGS` (the binary this build made).
inline CommandResult run_jampack(const std::string& args) {
  return run_shell(std::string(JAMPACK_BINARY) + " " + args);
}
#endif

// The frictional scene of the run tests (Hooke, mass-velocity damping gamma_n 0.5, linear history
// tangential spring, sliding friction mu_s; diameter 1, mass 1; seed 7) as case-file text, to
// which a test adds its [initial], [[stage]] and [output] tables.
inline std::string frictional_scene(double mu_s = 0.3, double dt = 0.03) {
  return fmt::format(R"([interaction]
kn = 1.0
damping = "mass_velocity"
gamma_n = 0.5
tangential = "linear_history"
kt = 0.2857142857142857
xgamma_t = 0.5
mu_s = {}
[particles]
diameter = 1.0
density = 1.909859317102744
[run]
dt = {}
seed = 7
)",
                     mu_s, dt);
}

// The per-atom rows of a LAMMPS text dump whose first column is `id`, frame by frame:
// frames[k][id] = the row's other columns in the order of its ITEM: ATOMS line. The oracle tests'
// own parser, independent of core/io's dump reader (which those dumps also cross-check); a row
// that does not parse as numbers throws, naming the file and line.
using DumpFrame = std::map<std::int64_t, std::vector<double>>;
inline std::vector<DumpFrame> read_dump_frames(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open the dump");
  std::vector<DumpFrame> frames;
  std::string line;
  bool atoms = false;
  for (int number = 1; std::getline(f, line); ++number) {
    if (line.rfind("ITEM:", 0) == 0) {
      atoms = line.rfind("ITEM: ATOMS", 0) == 0;
      if (atoms) frames.emplace_back();
      continue;
    }
    if (!atoms) continue;
    std::istringstream ss(line);
    std::int64_t id;
    std::vector<double> row;
    if (!(ss >> id)) throw std::runtime_error(fmt::format("{}:{}: no atom id in '{}'", path, number, line));
    for (double x; ss >> x;) row.push_back(x);
    if (!ss.eof()) throw std::runtime_error(fmt::format("{}:{}: not a number in '{}'", path, number, line));
    frames.back()[id] = std::move(row);
  }
  return frames;
}

struct Table {
  std::vector<std::string> comments;
  std::string header;
  std::vector<std::vector<double>> rows;
};

// A CSV file of numbers: its `#` lines, its header line and its rows.
inline Table read_csv(const std::string& path) {
  Table t;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind('#', 0) == 0) {
      t.comments.push_back(line);
    } else if (t.header.empty()) {
      t.header = line;
    } else {
      std::vector<double> row;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
      t.rows.push_back(row);
    }
  }
  return t;
}

// A column of a Table by its header name (the thermo.csv of jampack run, say).
inline std::vector<double> column(const Table& t, const std::string& name) {
  std::vector<std::string> names;
  std::stringstream ss(t.header);
  for (std::string c; std::getline(ss, c, ',');) names.push_back(c);
  const auto it = std::find(names.begin(), names.end(), name);
  BOOST_REQUIRE_MESSAGE(it != names.end(), "no column " << name << " in " << t.header);
  std::vector<double> out;
  for (const auto& row : t.rows) out.push_back(row[static_cast<std::size_t>(it - names.begin())]);
  return out;
}

#ifdef JAMPACK_BINARY
// Starts `jampack run CASE -o DIR --no-check --threads 1`, waits until DIR/thermo.csv holds a row
// beginning with `row` (e.g. "1,2000,") and sends SIGTERM: a run stopped partway, with the
// checkpoint of whatever step the signal met.
inline CommandResult run_interrupted_after_row(const std::string& case_file, const std::string& dir,
                                               const std::string& row) {
  return run_shell(fmt::format(
      "{0} run {1} -o {2} --no-check --threads 1 > {2}.out 2>&1 & pid=$!; "
      "while ! grep -q '^{3}' {2}/thermo.csv 2>/dev/null && kill -0 $pid 2>/dev/null; do sleep 0.01; done; "
      "kill -TERM $pid; wait $pid; echo \"status=$?\"",
      JAMPACK_BINARY, case_file, dir, row));
}
#endif

}  // namespace jampack::testing
