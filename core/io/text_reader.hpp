// Reading text input fast: the whole file in memory, a line cursor that knows its line number, and
// number parsing with std::from_chars whose errors name the file, the line and what was expected.
// No iostreams: a 10^7-atom dump is a few hundred MB of text and is parsed in one pass.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace jampack::io {

// The whole file's bytes. gzip files (recognised by their magic bytes, not by the name) are
// inflated into memory with zlib; other files are mapped read-only (mmap), which spares a copy and
// the page faults of a fresh buffer: a 1 GB dump maps in under a second where allocating and
// filling a buffer took six on a virtual machine.
// Throws InputError "PATH: cannot open for reading (...)" or "PATH: read failed (...)".
class TextFile {
 public:
  explicit TextFile(const std::string& path);
  ~TextFile();
  TextFile(const TextFile&) = delete;
  TextFile& operator=(const TextFile&) = delete;
  std::string_view text() const {
    return mapped_ ? std::string_view(mapped_, mapped_size_)
                   : std::string_view(inflated_.data(), inflated_.size());
  }

 private:
  std::vector<char> inflated_;
  const char* mapped_ = nullptr;
  std::size_t mapped_size_ = 0;
};

class LineCursor;

// The blank-separated fields (space, tab) of one line.
// Errors: "FILE:LINE: expected WHAT, found 'TOKEN'" (or "found end of line"); a NaN or an infinity
// where a number is expected: "FILE:LINE:COLUMN: expected WHAT, found 'nan', not a finite number".
class FieldCursor {
 public:
  // `column_offset`: 0-based column in the line where `text` starts (for messages).
  FieldCursor(std::string_view text, const LineCursor& lines, std::size_t column_offset = 0);

  bool at_end();  // no field left
  std::string_view next_token(std::string_view what);
  double next_double(std::string_view what);  // finite double
  std::int64_t next_int64(std::string_view what);
  int next_int(std::string_view what);
  // `count` consecutive fields into out[0..count).
  void next_doubles(double* out, int count, std::string_view what);
  void next_ints(int* out, int count, std::string_view what);
  // Throws "expected end of line after WHAT, found 'TOKEN'" if a field is left.
  void expect_end(std::string_view what);
  int column() const { return static_cast<int>(column_offset_ + token_start_) + 1; }  // 1-based

  // "FILE:LINE: expected WHAT, found 'TOKEN'" as an InputError.
  [[noreturn]] void fail_expected(std::string_view what, std::string_view token) const;

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t token_start_ = 0;
  std::size_t column_offset_;
  const LineCursor* lines_;

  // A number of type T parsed in place; throws unless it fills the whole field.
  template <typename T>
  T next_number(std::string_view what);
};

// Parses a whole token; false if it is not (entirely) a number of that kind. Doubles may be
// NaN or infinite here; FieldCursor rejects those. A leading '+' is accepted.
bool parse_double(std::string_view token, double& value);
bool parse_int64(std::string_view token, std::int64_t& value);

class LineCursor {
 public:
  // `text` must outlive the cursor; `path` names the file in messages.
  LineCursor(std::string_view text, std::string path);

  bool at_end() const { return pos_ >= text_.size(); }
  // The next line without its end of line ("\n" or "\r\n"); line_number() is then its number.
  // At the end of the text throws "FILE:LINE: expected WHAT, found end of file".
  std::string_view next_line(std::string_view what);
  // As next_line, but returns false at the end of the text.
  bool try_next_line(std::string_view& line);
  // Skips up to n lines without looking at them; returns how many were there.
  std::size_t skip_lines(std::size_t n);

  long line_number() const { return line_; }
  std::size_t bytes_left() const { return text_.size() - pos_; }
  const std::string& path() const { return path_; }
  std::string where() const;  // "FILE:LINE"
  FieldCursor fields(std::string_view line) const { return FieldCursor(line, *this); }
  // Throws InputError("FILE:LINE: message") for the current line, or for line `line`.
  [[noreturn]] void fail(std::string_view message) const { fail_at(line_, message); }
  [[noreturn]] void fail_at(long line, std::string_view message) const;

  // A position to return to (frames are scanned first, then one is parsed).
  struct Mark {
    std::size_t offset = 0;
    long line = 0;
  };
  Mark mark() const { return {pos_, line_}; }
  void seek(const Mark& m) {
    pos_ = m.offset;
    line_ = m.line;
  }

 private:
  std::string_view text_;
  std::string path_;
  std::size_t pos_ = 0;
  long line_ = 0;  // number of the line last returned (1-based); 0 before the first
};

// Leading and trailing blanks (space, tab, CR) removed.
std::string_view trim(std::string_view s);
// ASCII lower case (format names, XYZ keys).
std::string to_lower(std::string_view s);

}  // namespace jampack::io
