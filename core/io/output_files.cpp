#include "core/io/output_files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/text_writer.hpp"

namespace jampack {

void throw_write_error(const std::string& name, int error, const std::string& what) {
  const std::string message =
      fmt::format("{}: {} failed ({})", name, what, error ? std::strerror(error) : "unknown error");
  if (error == ENOSPC || error == EDQUOT || error == EFBIG)
    throw ResourceError(message + "; the previous file, if any, is left as it was");
  throw OutputError(message);
}

namespace io {
namespace {

// The temporaries being written, for the signal handlers: fixed storage, written before the slot
// is published, so a handler reads either a complete path or an empty slot (async-signal-safe:
// it only reads this table and calls unlink).
constexpr int max_temporaries = 32;
constexpr std::size_t max_path = 4096;
char temporary_paths[max_temporaries][max_path];
std::atomic<bool> slot_used[max_temporaries];

int register_temporary(const std::string& path) {
  if (path.size() >= max_path) return -1;
  for (int k = 0; k < max_temporaries; ++k) {
    bool expected = false;
    if (!slot_used[k].compare_exchange_strong(expected, true)) continue;
    std::memcpy(temporary_paths[k], path.c_str(), path.size() + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    return k;
  }
  return -1;  // table full: the temporary is still removed on exceptions, not on signals
}

void release_temporary(int slot) {
  if (slot < 0) return;
  temporary_paths[slot][0] = '\0';
  std::atomic_signal_fence(std::memory_order_seq_cst);
  slot_used[slot].store(false);
}

// A line for stderr when a signal ends the process (set_signal_message), written by the handler.
char signal_message[1024];
std::atomic<std::size_t> signal_message_size{0};

extern "C" void remove_temporaries_and_reraise(int sig) {
  if (const std::size_t n = signal_message_size.load(); n > 0) {
    const ssize_t ignored = ::write(STDERR_FILENO, signal_message, n);
    (void)ignored;
  }
  for (int k = 0; k < max_temporaries; ++k)
    if (temporary_paths[k][0] != '\0') ::unlink(temporary_paths[k]);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

std::atomic<int> deferred{0};

extern "C" void defer_first_signal(int sig) {
  int none = 0;
  if (!deferred.compare_exchange_strong(none, sig)) remove_temporaries_and_reraise(sig);
}

}  // namespace

void install_deferred_signals() {
  struct sigaction action {};
  action.sa_handler = defer_first_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &action, nullptr);
  ::signal(SIGXFSZ, SIG_IGN);
}

int deferred_signal() { return deferred.load(); }

void clear_deferred_signal() { deferred.store(0); }

void set_signal_message(const std::string& line) {
  signal_message_size.store(0);
  std::atomic_signal_fence(std::memory_order_seq_cst);
  const std::size_t n = std::min(line.size(), sizeof signal_message - 1);
  std::memcpy(signal_message, line.data(), n);
  std::atomic_signal_fence(std::memory_order_seq_cst);
  signal_message_size.store(n);
}

void end_by_signal(int sig) {
  remove_temporaries_and_reraise(sig);
  std::_Exit(128 + sig);  // not reached: the default action of sig ends the process
}

void make_output_directory(const std::string& path, const std::string& option) {
  if (std::filesystem::exists(path)) return;
  std::error_code ec;
  std::filesystem::create_directory(path, ec);
  if (ec)
    throw OutputError(fmt::format("{} {}: cannot create the directory ({})", option, path, ec.message()));
}

DirectoryLock::DirectoryLock(const std::string& dir, const std::string& option) {
  const std::string path = (std::filesystem::path(dir) / ".jampack.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw OutputError(fmt::format("{} {}: cannot create its lock file {} ({})", option, dir, path, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char owner[32] = {0};
    const ssize_t got = ::pread(fd_, owner, sizeof owner - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK)
      throw OutputError(fmt::format("{} {}: another jampack command (pid {}) is writing into this directory; wait for "
                                    "it to end or choose another directory",
                                    option, dir, got > 0 ? std::string(owner, std::strcspn(owner, "\n")) : "unknown"));
    throw OutputError(fmt::format("{} {}: cannot lock {} ({})", option, dir, path, std::strerror(error)));
  }
  // The pid, for a refused second command's message; best effort (the lock holds without it).
  const std::string pid = fmt::format("{}\n", ::getpid());
  const bool noted = ::ftruncate(fd_, 0) == 0 &&
                     ::pwrite(fd_, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
  static_cast<void>(noted);
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the file stays (harmless, reused next time)
}

void check_output_location(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  if (path.empty()) throw OutputError(fmt::format("{}: expected an output path, found ''", option));
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw OutputError(fmt::format("{} {}: is a directory, expected a file path", option, path));
  const fs::path parent = fs::path(path).parent_path();
  const std::string dir = parent.empty() ? "." : parent.string();
  if (!fs::exists(dir, ec))
    throw OutputError(fmt::format("{} {}: the directory {} does not exist", option, path, dir));
  if (!fs::is_directory(dir, ec))
    throw OutputError(fmt::format("{} {}: {} is not a directory", option, path, dir));
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw OutputError(fmt::format("{} {}: the directory {} is not writable ({})", option, path,
                                  dir, std::strerror(errno)));
}

TemporaryOutput::TemporaryOutput(std::string path)
    : path_(std::move(path)), temporary_(path_ + ".tmp") {
  slot_ = register_temporary(temporary_);
}

TemporaryOutput::~TemporaryOutput() {
  if (!committed_) std::remove(temporary_.c_str());
  release_temporary(slot_);
}

void TemporaryOutput::commit() {
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    throw OutputError(fmt::format("{}: cannot move the written file {} into place ({})", path_,
                                  temporary_, std::strerror(error)));
  }
  committed_ = true;
}

void install_signal_cleanup() {
  struct sigaction action {};
  action.sa_handler = remove_temporaries_and_reraise;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &action, nullptr);
  ::signal(SIGXFSZ, SIG_IGN);
}

void write_text_file(const std::string& path, const std::string& name, const std::string& text) {
  TextFileWriter out(path, name, false);
  out.write(text);
  out.close();
}

void write_text_file_atomically(const std::string& path, const std::string& text) {
  TemporaryOutput temporary(path);
  write_text_file(temporary.temporary(), path, text);
  temporary.commit();
}

}  // namespace io
}  // namespace jampack
