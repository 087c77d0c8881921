// Where a result came from: program version, the command line, and the input file's checksum.
#pragma once
#include <string>
#include <vector>

namespace jampack {

struct Provenance {
  std::string program = "jampack";
  std::string version = JAMPACK_VERSION;
  std::string command_line;    // the full command as typed
  std::string input_path;      // empty if none
  std::string input_checksum;  // "crc32:XXXXXXXX" of the input file's bytes, empty if none
  // Free-form "key = value" lines (method parameters, measured errors), written as # comments.
  std::vector<std::string> extra;

  static Provenance from_command_line(int argc, char** argv);
  void set_input(const std::string& path);  // fills input_path and input_checksum
  // The same, and the reader's notes on what it did to the input (Snapshot::reader_notes) as
  // extra lines.
  void set_input(const std::string& path, const std::vector<std::string>& reader_notes);
  void add_notes(const std::vector<std::string>& reader_notes);  // each line once
  // "# key: value" lines for CSV and text headers.
  std::string as_comment_lines() const;
};

// CRC-32 (zlib) of the whole file, as "crc32:%08x". Throws InputError if the file cannot be read.
std::string file_checksum(const std::string& path);
// The same of a string's bytes (file_checksum of a file holding them).
std::string text_checksum(const std::string& text);

}  // namespace jampack
