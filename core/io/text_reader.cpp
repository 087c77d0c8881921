#include "core/io/text_reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <memory>

#include "core/errors.hpp"
#include "core/memory.hpp"

namespace jampack::io {
namespace {

// `expected_size`: the inflated size if known, so that the buffer is allocated once.
std::vector<char> inflate_gzip_file(const std::string& path, std::size_t expected_size) {
  std::unique_ptr<gzFile_s, int (*)(gzFile)> file(gzopen(path.c_str(), "rb"), &gzclose);
  if (!file)
    throw InputError(fmt::format("{}: cannot open for reading ({})", path, std::strerror(errno)));
  gzbuffer(file.get(), 1 << 20);
  const auto fail_read = [&] {
    int code = 0;
    const char* message = gzerror(file.get(), &code);
    throw InputError(fmt::format("{}: read failed (corrupt gzip stream: {})", path,
                                 message ? message : "zlib error"));
  };
  std::vector<char> text;
  resize_large(text, std::max(expected_size + 1, std::size_t{1} << 16));  // huge pages if large
  std::size_t size = 0;
  for (;;) {
    const std::size_t room = text.size() - size;
    if (room < (std::size_t{1} << 16)) {  // nearly full: a small probe read finds the end
      char probe[1 << 16];
      const int got = gzread(file.get(), probe, sizeof probe);
      if (got < 0) fail_read();
      if (got == 0) break;
      // The buffer grows as inflated data arrives; a stream that inflates beyond memory (a
      // gzip bomb, or a genuinely huge file) is refused with its name.
      const std::size_t grown = std::max(2 * text.size(), size + sizeof probe);
      check_memory(static_cast<double>(grown), fmt::format("{}: inflating the gzip stream", path));
      resize_large(text, grown);
      std::memcpy(text.data() + size, probe, static_cast<std::size_t>(got));
      size += static_cast<std::size_t>(got);
      continue;
    }
    const int got = gzread(file.get(), text.data() + size,
                           static_cast<unsigned>(std::min<std::size_t>(room, INT_MAX)));
    if (got < 0) fail_read();
    if (got == 0) break;
    size += static_cast<std::size_t>(got);
  }
  text.resize(size);
  // zlib reports a gzip stream that ends early as Z_BUF_ERROR (zlib.h, gzread and gzclose_r).
  int code = Z_OK;
  gzerror(file.get(), &code);
  const int close_status = gzclose_r(file.release());
  if (code != Z_OK || close_status != Z_OK)
    throw InputError(fmt::format("{}: read failed (truncated or corrupt gzip stream)", path));
  return text;
}

}  // namespace

TextFile::TextFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0)
    throw InputError(fmt::format("{}: cannot open for reading ({})", path, std::strerror(errno)));
  struct stat info {};
  unsigned char magic[2] = {0, 0};
  const bool ok = ::fstat(fd, &info) == 0 && !S_ISDIR(info.st_mode);
  const bool gzip = ok && ::pread(fd, magic, 2, 0) == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
  // A gzip file ends with ISIZE, the inflated size modulo 2^32 (RFC 1952, section 2.3.1): a hint
  // for the first allocation only, never trusted. A value below the file's own size has wrapped
  // (or names only the last of several members); one above 1032 times it is impossible for
  // deflate (its largest ratio) and comes from a truncated or corrupt file. The buffer grows as
  // data arrives in every case.
  std::size_t isize = 0;
  if (gzip) {
    unsigned char tail[4] = {0, 0, 0, 0};
    if (info.st_size >= 18 && ::pread(fd, tail, 4, info.st_size - 4) == 4)
      isize = tail[0] | tail[1] << 8 | tail[2] << 16 | std::size_t{tail[3]} << 24;
    const auto file_size = static_cast<std::size_t>(info.st_size);
    if (isize < file_size) isize = 4 * file_size;
    isize = std::min(isize, 1032 * file_size);
  }
  if (ok && !gzip && info.st_size > 0) {
    int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
    flags |= MAP_POPULATE;
#endif
    void* map = ::mmap(nullptr, static_cast<std::size_t>(info.st_size), PROT_READ, flags, fd, 0);
    if (map != MAP_FAILED) {
      mapped_ = static_cast<const char*>(map);
      mapped_size_ = static_cast<std::size_t>(info.st_size);
    }
  }
  ::close(fd);
  if (!ok) throw InputError(fmt::format("{}: is a directory or unreadable, expected a file", path));
  // gzread reads plain files too: pipes and files that cannot be mapped come this way.
  if (!mapped_ && !(S_ISREG(info.st_mode) && info.st_size == 0))
    inflated_ = inflate_gzip_file(path, gzip ? isize : static_cast<std::size_t>(info.st_size));
}

TextFile::~TextFile() {
  if (mapped_) ::munmap(const_cast<char*>(mapped_), mapped_size_);
}

std::string_view trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

namespace {

// A leading '+' is skipped (std::from_chars rejects it), unless a sign follows it.
const char* skip_plus(const char* first, const char* last) {
  return last - first > 1 && *first == '+' && first[1] != '-' ? first + 1 : first;
}

template <typename T>
bool parse_whole(std::string_view token, T& value) {
  const char* last = token.data() + token.size();
  const char* first = skip_plus(token.data(), last);
  if (first == last) return false;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  return ec == std::errc() && ptr == last;
}

bool ends_field(const char* p, const char* last) {
  return p == last || *p == ' ' || *p == '\t' || *p == '\r';
}

}  // namespace

bool parse_double(std::string_view token, double& value) { return parse_whole(token, value); }
bool parse_int64(std::string_view token, std::int64_t& value) { return parse_whole(token, value); }

// ---- FieldCursor ----

FieldCursor::FieldCursor(std::string_view text, const LineCursor& lines, std::size_t column_offset)
    : text_(text), column_offset_(column_offset), lines_(&lines) {}

bool FieldCursor::at_end() {
  while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r'))
    ++pos_;
  return pos_ >= text_.size();
}

std::string_view FieldCursor::next_token(std::string_view what) {
  if (at_end()) {
    token_start_ = pos_;
    lines_->fail(fmt::format("expected {}, found end of line", what));
  }
  token_start_ = pos_;
  while (pos_ < text_.size() && text_[pos_] != ' ' && text_[pos_] != '\t' && text_[pos_] != '\r')
    ++pos_;
  return text_.substr(token_start_, pos_ - token_start_);
}

void FieldCursor::fail_expected(std::string_view what, std::string_view token) const {
  lines_->fail(fmt::format("expected {}, found '{}'", what, token));
}

// Numbers are parsed in place: std::from_chars reads from the field's start and must stop at
// its end (a blank or the end of the line); only a failure looks for the whole token.
template <typename T>
T FieldCursor::next_number(std::string_view what) {
  if (at_end()) next_token(what);  // throws "found end of line"
  token_start_ = pos_;
  const char* last = text_.data() + text_.size();
  T value;
  const auto [ptr, ec] = std::from_chars(skip_plus(text_.data() + pos_, last), last, value);
  if (ec != std::errc() || !ends_field(ptr, last)) fail_expected(what, next_token(what));
  pos_ = static_cast<std::size_t>(ptr - text_.data());
  return value;
}

double FieldCursor::next_double(std::string_view what) {
  const double value = next_number<double>(what);
  if (!std::isfinite(value))
    throw InputError(fmt::format("{}:{}:{}: expected {}, found '{}', not a finite number",
                                 lines_->path(), lines_->line_number(), column(), what,
                                 text_.substr(token_start_, pos_ - token_start_)));
  return value;
}

std::int64_t FieldCursor::next_int64(std::string_view what) {
  return next_number<std::int64_t>(what);
}

int FieldCursor::next_int(std::string_view what) {
  const std::int64_t value = next_int64(what);
  if (value < INT_MIN || value > INT_MAX)
    fail_expected(what, text_.substr(token_start_, pos_ - token_start_));
  return static_cast<int>(value);
}

void FieldCursor::next_doubles(double* out, int count, std::string_view what) {
  for (int k = 0; k < count; ++k) out[k] = next_double(what);
}

void FieldCursor::next_ints(int* out, int count, std::string_view what) {
  for (int k = 0; k < count; ++k) out[k] = next_int(what);
}

void FieldCursor::expect_end(std::string_view what) {
  if (!at_end()) {
    const std::string_view token = next_token("");
    lines_->fail(fmt::format("expected end of line after {}, found '{}'", what, token));
  }
}

// ---- LineCursor ----

LineCursor::LineCursor(std::string_view text, std::string path)
    : text_(text), path_(std::move(path)) {}

bool LineCursor::try_next_line(std::string_view& line) {
  if (at_end()) return false;
  const char* begin = text_.data() + pos_;
  const std::size_t left = text_.size() - pos_;
  const void* newline = std::memchr(begin, '\n', left);
  const std::size_t length =
      newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - begin) : left;
  line = std::string_view(begin, length);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ += newline ? length + 1 : length;
  ++line_;
  return true;
}

std::string_view LineCursor::next_line(std::string_view what) {
  std::string_view line;
  if (!try_next_line(line)) {
    ++line_;  // the line that is missing
    fail(fmt::format("expected {}, found end of file", what));
  }
  return line;
}

std::size_t LineCursor::skip_lines(std::size_t n) {
  // Whole blocks are passed by counting their newlines (a loop the compiler vectorises); the block
  // holding the n-th newline is walked with memchr.
  constexpr std::size_t block = 4096;
  std::size_t skipped = 0;
  while (text_.size() - pos_ >= block) {
    const char* begin = text_.data() + pos_;
    const auto in_block = static_cast<std::size_t>(std::count(begin, begin + block, '\n'));
    if (skipped + in_block >= n) break;
    skipped += in_block;
    pos_ += block;
  }
  line_ += static_cast<long>(skipped);
  while (skipped < n && !at_end()) {
    const void* newline = std::memchr(text_.data() + pos_, '\n', text_.size() - pos_);
    pos_ = newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - text_.data()) + 1
                   : text_.size();
    ++line_;
    ++skipped;
  }
  return skipped;
}

std::string LineCursor::where() const { return fmt::format("{}:{}", path_, line_); }

void LineCursor::fail_at(long line, std::string_view message) const {
  throw InputError(fmt::format("{}:{}: {}", path_, line, message));
}

}  // namespace jampack::io
