#include "core/io/xyz.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <vector>

#include "core/errors.hpp"
#include "core/io/frames.hpp"
#include "core/io/text_reader.hpp"
#include "core/memory.hpp"

namespace jampack::io {
namespace {

struct KeyValue {
  std::string key;         // lower case
  std::string value;       // unquoted, unescaped
  std::size_t column = 0;  // 0-based column of the value in the line
};

// key=value pairs of the comment line; a key without '=' is a flag and is kept with an empty value.
std::vector<KeyValue> parse_comment_line(std::string_view line, const LineCursor& lines) {
  std::vector<KeyValue> pairs;
  std::size_t i = 0;
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (i < line.size()) {
    if (blank(line[i])) {
      ++i;
      continue;
    }
    const std::size_t key_start = i;
    while (i < line.size() && line[i] != '=' && !blank(line[i])) ++i;
    KeyValue kv;
    kv.key = to_lower(line.substr(key_start, i - key_start));
    if (i < line.size() && line[i] == '=') {
      ++i;
      kv.column = i;
      if (i < line.size() && line[i] == '"') {
        ++i;
        kv.column = i;
        while (i < line.size() && line[i] != '"') {
          if (line[i] == '\\' && i + 1 < line.size()) ++i;
          kv.value += line[i++];
        }
        if (i >= line.size())
          lines.fail(fmt::format("expected a closing '\"' for the value of {}", kv.key));
        ++i;
      } else {
        while (i < line.size() && !blank(line[i])) kv.value += line[i++];
      }
    }
    pairs.push_back(std::move(kv));
  }
  return pairs;
}

// A quoted value for the comment line.
std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

enum class Property { species, pos, radius, id, velo, omega, image, density };
struct PropertySpec {
  std::string_view name;
  Property property;
  std::string_view types;  // letters accepted (R real, I integer, S string)
  int count;
};
constexpr PropertySpec known_properties[] = {{"species", Property::species, "SI", 1},
                                             {"type", Property::species, "SI", 1},
                                             {"pos", Property::pos, "R", 3},
                                             {"radius", Property::radius, "R", 1},
                                             {"id", Property::id, "I", 1},
                                             {"velo", Property::velo, "R", 3},
                                             {"omega", Property::omega, "R", 3},
                                             {"image", Property::image, "I", 3},
                                             {"density", Property::density, "R", 1}};

std::vector<Property> parse_properties(const KeyValue& kv, const LineCursor& lines) {
  std::vector<std::string_view> parts;
  std::string_view rest = kv.value;
  for (std::size_t colon; (colon = rest.find(':')) != std::string_view::npos;
       rest.remove_prefix(colon + 1))
    parts.push_back(rest.substr(0, colon));
  parts.push_back(rest);
  if (parts.size() % 3 != 0)
    lines.fail(fmt::format("expected Properties as name:type:count triples, found '{}'", kv.value));
  std::vector<Property> properties;
  for (std::size_t k = 0; k < parts.size(); k += 3) {
    const std::string name = to_lower(parts[k]);
    const auto spec = std::find_if(std::begin(known_properties), std::end(known_properties),
                                   [&](const PropertySpec& s) { return s.name == name; });
    if (spec == std::end(known_properties))
      lines.fail(
          fmt::format("unknown property '{}' in Properties; jampack reads species (or type), "
                      "pos, radius, id, velo, omega, image and density",
                      parts[k]));
    const std::string triple = fmt::format("{}:{}:{}", parts[k], parts[k + 1], parts[k + 2]);
    if (parts[k + 1].size() != 1 || spec->types.find(parts[k + 1][0]) == std::string_view::npos ||
        parts[k + 2] != std::to_string(spec->count))
      lines.fail(fmt::format("expected property {} with type {} and {} column{}, found '{}'",
                             spec->name, spec->types, spec->count, spec->count == 1 ? "" : "s",
                             triple));
    if (std::find(properties.begin(), properties.end(), spec->property) != properties.end())
      lines.fail(fmt::format("property '{}' appears twice in Properties", parts[k]));
    properties.push_back(spec->property);
  }
  if (std::find(properties.begin(), properties.end(), Property::pos) == properties.end())
    lines.fail("expected pos:R:3 in Properties");
  return properties;
}

bool parse_bool(std::string_view token, const LineCursor& lines) {
  const std::string t = to_lower(token);
  if (t == "t" || t == "true" || t == "1") return true;
  if (t == "f" || t == "false" || t == "0") return false;
  lines.fail(fmt::format("expected T or F in pbc, found '{}'", token));
}

// The comment line: box, step, time, periodicity and the column layout.
std::vector<Property> read_comment_line(std::string_view line, const LineCursor& lines,
                                        Snapshot& s) {
  bool have_lattice = false, have_properties = false;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H;
  std::vector<Property> properties;
  for (const KeyValue& kv : parse_comment_line(line, lines)) {
    FieldCursor f(kv.value, lines, kv.column);
    if (kv.key == "lattice") {
      for (int edge = 0; edge < 3; ++edge)
        for (int k = 0; k < 3; ++k) H(k, edge) = f.next_double("9 numbers in Lattice");
      f.expect_end("the 9 numbers of Lattice");
      have_lattice = true;
    } else if (kv.key == "origin") {
      for (int k = 0; k < 3; ++k) origin(k) = f.next_double("3 numbers in Origin");
      f.expect_end("the 3 numbers of Origin");
    } else if (kv.key == "properties") {
      properties = parse_properties(kv, lines);
      have_properties = true;
    } else if (kv.key == "time") {
      s.time = f.next_double("a number for Time");
      f.expect_end("Time");
    } else if (kv.key == "timestep") {
      s.step = f.next_int64("an integer for Timestep");
      f.expect_end("Timestep");
    } else if (kv.key == "pbc") {
      for (int k = 0; k < 3; ++k)
        s.periodic[k] = parse_bool(f.next_token("3 flags T/F in pbc"), lines);
      f.expect_end("the 3 flags of pbc");
    }
  }
  if (!have_lattice)
    lines.fail("expected Lattice=\"ax ay az bx by bz cx cy cz\" on the comment line");
  if (!have_properties)
    lines.fail("expected Properties=species:S:1:pos:R:3:... on the comment line");
  s.box = Box::from_matrix(origin, H, fmt::format("{} (Lattice)", lines.where()));
  return properties;
}

void read_particles(LineCursor& lines, std::size_t n, const std::vector<Property>& properties,
                    Particles& p) {
  p.resize(n);
  const auto has = [&](Property q) {
    return std::find(properties.begin(), properties.end(), q) != properties.end();
  };
  if (has(Property::radius)) resize_large(p.radius, n);
  if (has(Property::velo)) resize_large(p.velocity, 3 * n);
  if (has(Property::omega)) resize_large(p.omega, 3 * n);
  if (has(Property::image)) resize_large(p.image, 3 * n);
  if (has(Property::density)) resize_large(p.density, n);
  for (std::size_t i = 0; i < n; ++i) {
    FieldCursor f = lines.fields(lines.next_line("a particle line"));
    for (Property q : properties) {
      switch (q) {
        case Property::species:
          p.type[i] = f.next_int("an integer species (the LAMMPS atom type)");
          break;
        case Property::pos:
          f.next_doubles(&p.position[3 * i], 3, "a coordinate of pos");
          break;
        case Property::radius:
          p.radius[i] = f.next_double("a radius");
          break;
        case Property::id:
          p.id[i] = f.next_int64("an integer id");
          break;
        case Property::velo:
          f.next_doubles(&p.velocity[3 * i], 3, "a component of velo");
          break;
        case Property::omega:
          f.next_doubles(&p.omega[3 * i], 3, "a component of omega");
          break;
        case Property::image:
          f.next_ints(&p.image[3 * i], 3, "an integer image flag");
          break;
        case Property::density:
          p.density[i] = f.next_double("a density");
          break;
      }
    }
    f.expect_end("the columns named in Properties");
  }
}

// The particle count line of a frame; false at the end of the text (blank lines aside).
bool read_count_line(LineCursor& lines, std::int64_t& n) {
  std::string_view line;
  do {
    if (!lines.try_next_line(line)) return false;
  } while (trim(line).empty());
  FieldCursor f = lines.fields(line);
  n = f.next_int64("the number of particles (an integer) on the first line of a frame");
  f.expect_end("the number of particles");
  if (n < 0) lines.fail(fmt::format("expected a number of particles >= 0, found {}", n));
  return true;
}

}  // namespace

Snapshot read_xyz(const std::string& path, const ReadOptions& options) {
  const TextFile file(path);
  LineCursor lines(file.text(), path);
  const auto frames = frame_starts(lines, options.frame, [](LineCursor& l, std::size_t) {
    std::int64_t n = 0;
    if (!read_count_line(l, n)) return false;
    const long count_line = l.line_number();
    const auto want = static_cast<std::size_t>(n) + 1;  // the comment line and n particles
    const std::size_t present = l.skip_lines(want);
    if (present < want)
      l.fail_at(l.line_number() + 1,
                fmt::format("expected {} particle lines after the comment line (frame at line "
                            "{}), found end of file after {}",
                            n, count_line, present == 0 ? 0 : present - 1));
    return true;
  });
  if (frames.empty())
    throw InputError(fmt::format("{}: no frame found, expected a particle count", path));
  lines.seek(frames[frame_index(options.frame, frames.size(), path)]);
  std::int64_t n = 0;
  read_count_line(lines, n);
  Snapshot s;
  const std::vector<Property> properties =
      read_comment_line(lines.next_line("the comment line"), lines, s);
  read_particles(lines, static_cast<std::size_t>(n), properties, s.particles);
  return s;
}

void write_xyz(TextFileWriter& out, const Snapshot& snapshot, const Provenance& provenance) {
  const Particles& p = snapshot.particles;
  const Eigen::Matrix3d& H = snapshot.box.matrix();
  const Eigen::Vector3d& o = snapshot.box.origin();
  std::string properties = "species:S:1:pos:R:3";
  if (p.has_radius()) properties += ":radius:R:1";
  properties += ":id:I:1";
  if (p.has_velocity()) properties += ":velo:R:3";
  if (p.has_omega()) properties += ":omega:R:3";
  if (p.has_image()) properties += ":image:I:3";
  if (p.has_density()) properties += ":density:R:1";
  const auto flag = [](bool b) { return b ? 'T' : 'F'; };
  out.print(
      "{}\nLattice=\"{} {} {} {} {} {} {} {} {}\" Origin=\"{} {} {}\" Properties={} Time={} "
      "Timestep={} pbc=\"{} {} {}\"",
      p.size(), H(0, 0), H(1, 0), H(2, 0), H(0, 1), H(1, 1), H(2, 1), H(0, 2), H(1, 2), H(2, 2),
      o(0), o(1), o(2), properties, snapshot.time, snapshot.step, flag(snapshot.periodic[0]),
      flag(snapshot.periodic[1]), flag(snapshot.periodic[2]));
  out.print(" jampack_version={} jampack_command={}", quoted(provenance.version),
            quoted(provenance.command_line));
  if (!provenance.input_path.empty())
    out.print(" jampack_input={} jampack_input_checksum={}", quoted(provenance.input_path),
              quoted(provenance.input_checksum));
  out.write("\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    out.print("{} {} {} {}", p.type[i], p.position[3 * i], p.position[3 * i + 1],
              p.position[3 * i + 2]);
    if (p.has_radius()) out.print(" {}", p.radius[i]);
    out.print(" {}", p.id[i]);
    if (p.has_velocity())
      out.print(" {} {} {}", p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
    if (p.has_omega())
      out.print(" {} {} {}", p.omega[3 * i], p.omega[3 * i + 1], p.omega[3 * i + 2]);
    if (p.has_image())
      out.print(" {} {} {}", p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]);
    if (p.has_density()) out.print(" {}", p.density[i]);
    out.write("\n");
  }
}

}  // namespace jampack::io
