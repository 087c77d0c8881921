// Writing text output fast: lines are formatted with fmt into a memory buffer that goes to the file
// in 1 MiB blocks, through zlib's gzwrite when the output is to be gzip-compressed.
// Doubles are formatted by fmt's "{}", the shortest string that reads back as the same double.
#pragma once
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <string>
#include <string_view>
#include <zlib.h>

#include "core/errors.hpp"

namespace jampack::io {

class TextFileWriter {
 public:
  // Creates (truncates) `path`; `name` is the file named in messages (the final path when `path`
  // is a temporary). Throws InputError if the file cannot be created.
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
    buffer_.append(text.data(), text.data() + text.size());
    if (buffer_.size() >= (1u << 20)) flush();
  }
  // Flushes and closes; throws InputError if any write failed (disk full, quota).
  void close() {
    flush();
    int status = 0;
    if (gz_) status = gzclose_w(gz_) == Z_OK ? 0 : -1;
    if (file_) status = std::fclose(file_);
    gz_ = nullptr;
    file_ = nullptr;
    if (status != 0) throw InputError(fmt::format("{}: writing failed while closing", name_));
  }
  const std::string& name() const { return name_; }

 private:
  void flush() {
    if (buffer_.size() == 0) return;
    bool ok;
    if (gz_)
      ok = gzwrite(gz_, buffer_.data(), static_cast<unsigned>(buffer_.size())) ==
           static_cast<int>(buffer_.size());
    else
      ok = std::fwrite(buffer_.data(), 1, buffer_.size(), file_) == buffer_.size();
    if (!ok) throw InputError(fmt::format("{}: writing failed ({})", name_, std::strerror(errno)));
    buffer_.clear();
  }
  [[noreturn]] void fail_open() const {
    throw InputError(
        fmt::format("{}: cannot create file for writing ({})", name_, std::strerror(errno)));
  }

  std::string name_;
  gzFile gz_ = nullptr;
  std::FILE* file_ = nullptr;
  fmt::memory_buffer buffer_;
};

}  // namespace jampack::io
