// A case file read once: its text (kept for run.log and a checkpoint's identity) and the TOML
// document parsed from that text. read_scene and read_protocol take one, so a run reads and parses
// its case file exactly once and the text it records is the text it ran.
#pragma once
#include <toml++/toml.h>

#include <string>

#include "core/contact_params.hpp"

namespace jampack {

struct CaseDocument {
  std::string path;  // as the caller named it (messages quote it)
  std::string text;  // the file's bytes
  toml::table doc;   // parsed from `text`
};

// Reads and parses `path`; InputError naming the file (and line:column of a TOML error).
CaseDocument read_case_document(const std::string& path);

// [interaction], [particles], [run], [walls], [gravity] of a parsed case (read_scene(path) is this
// on read_case_document(path)).
Scene read_scene(const CaseDocument& c);

}  // namespace jampack
