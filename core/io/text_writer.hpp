// Writing text output fast: lines are formatted with fmt into a memory buffer that goes to the file
// in 1 MiB blocks, through zlib's gzwrite when the output is to be gzip-compressed.
// Doubles are formatted by fmt's "{}", the shortest string that reads back as the same double.
#pragma once
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <fmt/format.h>
#include <string>
#include <string_view>
#include <vector>
#include <zlib.h>

#include "core/errors.hpp"

namespace jampack::io {

class TextFileWriter {
 public:
  // Creates (truncates) `path`; `name` is the file named in messages (the final path when `path`
  // is a temporary). Throws OutputError (ResourceError if the disk is full) if it cannot be created.
  TextFileWriter(const std::string& path, const std::string& name, bool gzip) : name_(name) {
    if (gzip) {
      gz_ = gzopen(path.c_str(), "wb");
      if (!gz_) fail_open();
    } else {
      file_ = std::fopen(path.c_str(), "wb");
      if (!file_) fail_open();
    }
  }
  TextFileWriter(const TextFileWriter&) = delete;
  TextFileWriter& operator=(const TextFileWriter&) = delete;
  ~TextFileWriter() {
    if (gz_) gzclose_w(gz_);
    if (file_) std::fclose(file_);
  }

  template <typename... Args>
  void print(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(fmt::appender(buffer_), format, std::forward<Args>(args)...);
    if (buffer_.size() >= (1u << 20)) flush();
  }
  void write(std::string_view text) {
    if (text.size() >= (1u << 20)) {  // large blocks (an HDF5 image) go straight to the file
      flush();
      write_block(text.data(), text.size());
      return;
    }
    buffer_.append(text.data(), text.data() + text.size());
    if (buffer_.size() >= (1u << 20)) flush();
  }
  // Appends the bytes of the file `path` (written earlier, e.g. a temporary of rows), 1 MB at a
  // time; OutputError naming both files if it cannot be read.
  void append_file(const std::string& path) {
    std::FILE* in = std::fopen(path.c_str(), "rb");
    if (!in) throw OutputError(fmt::format("{}: cannot read back {}: {}", name_, path, std::strerror(errno)));
    std::vector<char> piece(std::size_t{1} << 20);
    for (std::size_t got; (got = std::fread(piece.data(), 1, piece.size(), in)) > 0;)
      write(std::string_view(piece.data(), got));
    const bool failed = std::ferror(in) != 0;
    std::fclose(in);
    if (failed) throw OutputError(fmt::format("{}: reading back {} failed", name_, path));
  }
  // Flushes, syncs (plain files) and closes; throws ResourceError if the disk filled up or a
  // quota or file-size limit was reached, OutputError for any other failed write.
  void close() {
    flush();
    int status = 0;
    errno = 0;
    if (gz_) status = gzclose_w(gz_) == Z_OK ? 0 : -1;
    if (file_) {
      status = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0 ? 0 : -1;
      const int error = errno;
      if (std::fclose(file_) != 0 && status == 0) status = -1;
      if (error) errno = error;
    }
    gz_ = nullptr;
    file_ = nullptr;
    if (status != 0) throw_write_error(name_, errno, "writing (while closing)");
  }
  const std::string& name() const { return name_; }

 private:
  void flush() {
    if (buffer_.size() == 0) return;
    write_block(buffer_.data(), buffer_.size());
    buffer_.clear();
  }
  void write_block(const char* data, std::size_t size) {
    constexpr std::size_t piece = std::size_t{1} << 30;  // gzwrite takes an unsigned count
    for (std::size_t done = 0; done < size;) {
      const std::size_t n = std::min(piece, size - done);
      errno = 0;
      const bool ok = gz_ ? gzwrite(gz_, data + done, static_cast<unsigned>(n)) == static_cast<int>(n)
                          : std::fwrite(data + done, 1, n, file_) == n;
      if (!ok) throw_write_error(name_, errno, "writing");
      done += n;
    }
  }
  [[noreturn]] void fail_open() const { throw_write_error(name_, errno, "creating the file"); }

  std::string name_;
  gzFile gz_ = nullptr;
  std::FILE* file_ = nullptr;
  fmt::memory_buffer buffer_;
};

}  // namespace jampack::io
