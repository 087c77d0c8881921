#include "core/provenance.hpp"

#include <algorithm>

#include <cstdio>
#include <fmt/format.h>
#include <memory>
#include <zlib.h>

#include "core/errors.hpp"

namespace jampack {

Provenance Provenance::from_command_line(int argc, char** argv) {
  Provenance p;
  for (int i = 0; i < argc; ++i) {
    if (i) p.command_line += ' ';
    p.command_line += argv[i];
  }
  return p;
}

void Provenance::set_input(const std::string& path, const std::vector<std::string>& reader_notes) {
  set_input(path);
  add_notes(reader_notes);
}

void Provenance::add_notes(const std::vector<std::string>& reader_notes) {
  for (const std::string& line : reader_notes)
    if (std::find(extra.begin(), extra.end(), line) == extra.end()) extra.push_back(line);
}

void Provenance::set_input(const std::string& path) {
  input_path = path;
  input_checksum = file_checksum(path);
}

std::string Provenance::as_comment_lines() const {
  std::string s = fmt::format("# {} {}\n", program, version);
  if (!command_line.empty()) s += fmt::format("# command: {}\n", command_line);
  if (!input_path.empty()) s += fmt::format("# input: {} ({})\n", input_path, input_checksum);
  for (const auto& e : extra) s += fmt::format("# {}\n", e);
  return s;
}

std::string file_checksum(const std::string& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InputError(fmt::format("{}: cannot open file for reading", path));
  uLong crc = crc32(0L, Z_NULL, 0);
  std::vector<unsigned char> buf(1 << 20);
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), f.get())) > 0)
    crc = crc32(crc, buf.data(), static_cast<uInt>(n));
  return fmt::format("crc32:{:08x}", crc);
}

std::string text_checksum(const std::string& text) {
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const unsigned char*>(text.data()),
                          static_cast<uInt>(text.size()));
  return fmt::format("crc32:{:08x}", crc);
}

}  // namespace jampack
