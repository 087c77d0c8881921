// The output directory of one `jampack run`: the files that make up a run, and the checks that
// keep a directory holding exactly one run (never an earlier run's final files beside a newer
// run's log, never a continuation spliced onto another run's rows).
//
//   thermo.csv     # provenance lines (one is "# case: PATH (crc32:...)"), the header, the rows
//   final.h5       the final state with springs;  final.data  the same as a LAMMPS data file
//   checkpoint.h5  what a continued run needs, with the run's identity (RunIdentity)
//   snapshots.h5   one frame per [output] snapshots step;  run.log  what happened
//
// A fresh run refuses a directory that holds any of them (OutputError, exit 6) unless told to
// overwrite; it then removes them only once every check before the dynamics has passed, so a run
// that is refused (bad input, a failed gate) leaves the earlier run as it was.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace jampack::io {

// The files of a run, in the order the messages list them.
const std::vector<std::string>& run_file_names();

// The run files (names from run_file_names()) present in `dir`, with their temporaries (NAME.tmp).
std::vector<std::string> existing_run_files(const std::string& dir);

// Refuses a fresh run into a directory that holds an earlier run: OutputError naming the files
// and the ways out (another -o, --restart DIR/checkpoint.h5, --overwrite). No-op if none is there.
// How the messages name the caller's options (the CLI's, or the Python module's arguments).
struct RunOptionNames {
  std::string output = "-o", restart = "--restart", overwrite = "--overwrite";
};
void refuse_occupied_directory(const std::string& dir, const std::vector<std::string>& present,
                               const RunOptionNames& names = {});

// Removes every run file of `dir` (and its temporary), the final files first and run.log last;
// OutputError naming a file that cannot be removed.
void remove_run_files(const std::string& dir);

// What identifies a run, stored in its checkpoint and checked when it is continued.
struct RunIdentity {
  std::string case_text;        // the case file's bytes when the run started
  std::string case_checksum;    // "crc32:..." of those bytes (as in thermo.csv's "# case:" line)
  std::string initial_checksum; // of the [initial] file; empty for a random start
  std::int64_t particles = 0;   // N
  std::int64_t thermo_rows = 0; // data rows of thermo.csv written up to the checkpoint
  std::int64_t frames = 0;      // frames of snapshots.h5 written up to the checkpoint
};

// A line that differs between two texts (1-based; a side without the line is absent).
struct DifferingLine {
  std::size_t line = 0;
  std::optional<std::string> then, now;
};
// Every line where `then` and `now` differ, in order.
std::vector<DifferingLine> differing_lines(const std::string& then, const std::string& now);

// The lines that differ between two case texts, as "line K: 'A' in the checkpoint's case, 'B'
// now" (at most `limit` of them, then "and M more"); empty if the texts are the same.
std::string case_difference(const std::string& then, const std::string& now, std::size_t limit = 4);

// The text of thermo.csv kept for a continuation: its comment lines, the header and the rows up to
// (stage, step) (the rows an interrupted run wrote after its last checkpoint are written again by
// the continued run), after checking that it is the thermo.csv of the run `id` identifies: the same
// case checksum and exactly id.thermo_rows rows up to the checkpoint (fewer: cut short; more:
// another run's). InputError naming the file and what differs. The file is not changed: the
// caller writes the text back once the continuation has passed its checks.
std::string thermo_through(const std::string& path, int stage, std::int64_t step, const RunIdentity& id);

// Whether snapshots.h5 `path` holds exactly the id.frames frames the run had written by its
// checkpoint at (absolute) step `step`: InputError naming the file if it is missing or differs.
void check_frames_through(const std::string& path, std::int64_t step, const RunIdentity& id);

}  // namespace jampack::io
