// Outputs that are complete or absent. Every file jampack writes goes first to PATH.tmp, which is
// renamed onto PATH only when the whole file is written and closed, so a crash, a full disk or a
// signal never leaves a half-written PATH, and an existing PATH survives a failed write.
//
// * check_output_location(): before any work, a command checks that each output can be created
//   (its directory exists and is writable, the path is not a directory), so that a failed command
//   writes nothing and a long run does not fail at its end.
// * TemporaryOutput: the PATH.tmp of one file; removed when it goes out of scope uncommitted (an
//   exception), and by the signal handlers of install_signal_cleanup() on SIGINT/SIGTERM/SIGHUP.
//   commit() renames it into place.
#pragma once
#include <string>

namespace jampack::io {

// Throws OutputError naming `option` (e.g. "-o", "--plot") and `path` if `path` cannot be
// created: empty, its directory missing or not writable, or `path` an existing directory.
void check_output_location(const std::string& path, const std::string& option);

// Creates the output directory `path` if it does not exist (its parent must); OutputError naming
// `option` otherwise. For commands that write several files into one directory.
void make_output_directory(const std::string& path, const std::string& option);

// Holds an exclusive lock on the output directory `dir` (flock of DIR/.jampack.lock, which holds
// the owner's pid) for its lifetime, so that two commands never write into one directory at once
// (their appends to thermo.csv and snapshots.h5 would interleave). The kernel drops the lock when
// the process ends, kill -9 included, so no lock outlives its owner. Throws OutputError naming
// `option`, the directory and the pid that holds it.
class DirectoryLock {
 public:
  DirectoryLock(const std::string& dir, const std::string& option);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

class TemporaryOutput {
 public:
  // The temporary for the final path `path` (path + ".tmp"); registered for removal on a signal.
  explicit TemporaryOutput(std::string path);
  ~TemporaryOutput();  // removes the temporary unless committed
  TemporaryOutput(const TemporaryOutput&) = delete;
  TemporaryOutput& operator=(const TemporaryOutput&) = delete;

  const std::string& temporary() const { return temporary_; }
  const std::string& final_path() const { return path_; }
  // Renames the temporary onto the final path (atomic on one file system); OutputError if not.
  void commit();

 private:
  std::string path_, temporary_;
  int slot_ = -1;  // in the signal handler's table
  bool committed_ = false;
};

// Writes `text` to `path` (a temporary, named `name` in messages); OutputError or, for a full
// disk, ResourceError if it cannot.
void write_text_file(const std::string& path, const std::string& name, const std::string& text);
// Writes `text` to path via path.tmp + rename.
void write_text_file_atomically(const std::string& path, const std::string& text);

// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every registered temporary and then
// end the process by the same signal (exit status 128 + signal number in a shell), and ignores
// SIGXFSZ so that a file-size limit (ulimit -f) is a failed write (EFBIG) reported as such.
void install_signal_cleanup();

// For a long run that checkpoints when asked to stop: the first SIGINT, SIGTERM or SIGHUP only
// records itself (deferred_signal() returns it; 0 if none came), so that the run can write its
// checkpoint and then end_by_signal(); a second one ends the process at once, as
// install_signal_cleanup() does. Either way the exit status is 128 + the signal number.
void install_deferred_signals();
int deferred_signal();
// Forgets a signal deferred earlier (a library caller that runs several runs in one process clears
// it, then installs the handlers, before each).
void clear_deferred_signal();
// A line (with its newline) that a signal ending the process writes to stderr first, e.g. what an
// interrupted stage of a command leaves behind; "" for none. At most 1023 bytes are kept.
void set_signal_message(const std::string& line);
[[noreturn]] void end_by_signal(int sig);

}  // namespace jampack::io
