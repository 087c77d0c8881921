#include "core/io/isolated_read.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <fmt/format.h>
#include <new>
#include <string>
#include <type_traits>

#include "core/errors.hpp"
#include "core/memory.hpp"

namespace jampack::io {

namespace {

// The child's answer: a tag byte (0 = the read completed, 1..6 = an error type), then for an
// error its message as (length, bytes). Only ever read by the process that forked the writer.
class Out {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    bytes_ += s;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class In {
 public:
  explicit In(const std::string& b) : b_(b) {}
  template <class T>
  T pod() {
    T v;
    if (sizeof v > b_.size() - at_) throw std::logic_error("isolated read: truncated message");
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > b_.size() - at_) throw std::logic_error("isolated read: truncated message");
    std::string s = b_.substr(at_, n);
    at_ += n;
    return s;
  }

 private:
  const std::string& b_;
  std::size_t at_ = 0;
};

// What identifies the file's contents for the parent's second read: device, inode, size, mtime.
struct FileStamp {
  dev_t device = 0;
  ino_t inode = 0;
  off_t size = 0;
  std::int64_t mtime_ns = 0;
  bool operator==(const FileStamp&) const = default;
};
bool stamp_of(const std::string& path, FileStamp& f) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  f = {st.st_dev, st.st_ino, st.st_size,
       static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
  return true;
}

// Error types as tags, in the order core/errors.hpp declares them.
enum Tag : std::uint8_t { input = 1, numerical, resource, check, output, other };

std::string encode_error(Tag tag, const char* what) {
  Out o;
  o.pod(static_cast<std::uint8_t>(tag));
  o.str(what);
  return o.bytes();
}

[[noreturn]] void rethrow(Tag tag, const std::string& what) {
  switch (tag) {
    case input: throw InputError(what);
    case numerical: throw NumericalError(what);
    case resource: throw ResourceError(what);
    case check: throw CheckFailed(what);
    case output: throw OutputError(what);
    default: throw std::runtime_error(what);
  }
}

bool write_all(int fd, const std::string& b) {
  std::size_t done = 0;
  while (done < b.size()) {
    const ssize_t w = ::write(fd, b.data() + done, b.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    done += static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

Snapshot read_isolated(const std::string& path, const std::function<Snapshot()>& read,
                       double time_limit) {
  FileStamp before;
  if (!stamp_of(path, before)) return read();  // the reader names the missing file
  int fds[2];
  if (::pipe(fds) != 0) return read();  // no pipe: read in this process
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return read();
  }
  if (child == 0) {
    ::close(fds[0]);
    // The child's address space may grow by at most 80 % of the memory available now: a damaged
    // file whose metadata makes HDF5 allocate without end then fails an allocation (an error)
    // instead of running the machine out of memory.
    const double available = available_memory_bytes();
    if (available > 0) {
      rlimit now{};
      std::ifstream status("/proc/self/status");
      double vm_kb = 0;
      for (std::string line; std::getline(status, line);)
        if (line.rfind("VmSize:", 0) == 0) vm_kb = std::atof(line.c_str() + 7);
      if (::getrlimit(RLIMIT_AS, &now) == 0 && vm_kb > 0) {
        const double cap = vm_kb * 1024 + 0.8 * available;
        if (now.rlim_cur == RLIM_INFINITY || cap < static_cast<double>(now.rlim_cur)) {
          now.rlim_cur = static_cast<rlim_t>(cap);
          ::setrlimit(RLIMIT_AS, &now);
        }
      }
    }
    std::string message;
    try {
      read();  // the whole parse, every dataset converted; the result is dropped
      Out ok;
      ok.pod(std::uint8_t{0});
      message = ok.bytes();
    } catch (const InputError& e) {
      message = encode_error(input, e.what());
    } catch (const NumericalError& e) {
      message = encode_error(numerical, e.what());
    } catch (const ResourceError& e) {
      message = encode_error(resource, e.what());
    } catch (const CheckFailed& e) {
      message = encode_error(check, e.what());
    } catch (const OutputError& e) {
      message = encode_error(output, e.what());
    } catch (const std::bad_alloc&) {
      message = encode_error(resource, (path + ": not enough memory to read it").c_str());
    } catch (const std::exception& e) {
      message = encode_error(other, e.what());
    }
    // _exit: no atexit handlers (HDF5's library close is where damaged files crash).
    ::_exit(write_all(fds[1], message) ? 0 : 1);
  }
  ::close(fds[1]);
  std::string bytes;
  char buf[1 << 16];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(time_limit);
  for (;;) {
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    pollfd pfd{fds[0], POLLIN, 0};
    const int ready = left > 0 ? ::poll(&pfd, 1, static_cast<int>(std::min(left, 3600.0) * 1000) + 1) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {  // the reader loops: a damaged file
      ::kill(child, SIGKILL);
      ::close(fds[0]);
      while (::waitpid(child, nullptr, 0) < 0 && errno == EINTR) {
      }
      throw InputError(fmt::format("{}: the HDF5 library did not finish reading it in {:.0f} s (a damaged "
                                   "file can make it loop); expected an intact H5MD file",
                                   path, time_limit));
    }
    const ssize_t r = ::read(fds[0], buf, sizeof buf);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    bytes.append(buf, static_cast<std::size_t>(r));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status))
    throw InputError(fmt::format("{}: the HDF5 library crashed reading it (signal {}, {}): the file is "
                                 "damaged; expected an intact H5MD file",
                                 path, WTERMSIG(status), strsignal(WTERMSIG(status))));
  // A child that exits with a failure before it wrote anything was ended inside the library (its
  // own exit, or a sanitizer's report of a fault in it, where a Release build dies by a signal).
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0 && bytes.empty())
    throw InputError(fmt::format("{}: the HDF5 library ended the reading process (exit status {}) before it "
                                 "returned: the file is damaged; expected an intact H5MD file",
                                 path, WEXITSTATUS(status)));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || bytes.empty())
    throw std::runtime_error(fmt::format("{}: the reading process failed (status {})", path, status));
  In in(bytes);
  const auto tag = in.pod<std::uint8_t>();
  if (tag != 0) rethrow(static_cast<Tag>(tag), in.str());
  // The child read the file to the end: the same library on the same bytes does so again here.
  FileStamp after;
  if (!stamp_of(path, after) || !(after == before))
    throw InputError(fmt::format("{}: the file changed while it was being read; expected a file that "
                                 "no other process is writing", path));
  return read();
}

}  // namespace jampack::io
